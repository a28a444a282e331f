"""Union types, ``(either a b)``, on the ferries domain of the feature corpus."""

import pytest

from services.pddl import PddlSemanticError, parse_domain, relaxed_reachability
from services.pddl.model import either_type, type_members
from services.pddl.parser import parse_condition
from services.pddl.semantics import holds, is_applicable
from tests.pddl.features import load

PROBLEM = load("ferries")
DOMAIN = PROBLEM.domain


def test_either_names_are_canonical():
    assert either_type(["truck", "car", "car"]) == "(either car truck)"
    assert either_type(["car"]) == "car"
    assert either_type(["car", "object"]) == "object"
    assert type_members("(either car truck)") == ("car", "truck")
    assert type_members("car") == ("car",)


def test_parameters_predicates_functions_and_constants():
    assert DOMAIN.actions["drive"].params[0].type == "(either car truck)"
    assert DOMAIN.predicates["route"].params[0].type == "(either island port)"
    assert DOMAIN.functions["spot"].value_type == "(either place truck)"
    assert DOMAIN.constants["ferry"] == "(either place vehicle)"
    assert PROBLEM.objects_of_type("(either car truck)") == {"c1", "t1"}
    # The ferry is an object of both its types.
    assert DOMAIN.is_subtype("(either place vehicle)", "vehicle")
    assert DOMAIN.is_subtype("(either place vehicle)", "place")
    assert "ferry" in PROBLEM.objects_of_type("vehicle")
    assert "ferry" not in PROBLEM.objects_of_type("(either car truck)")
    assert DOMAIN.is_subtype("truck", "(either place truck)")
    assert not DOMAIN.is_subtype("car", "(either place truck)")


def test_objects_are_type_checked_against_a_union():
    condition = parse_condition("(= (spot k1) t1)", PROBLEM)
    assert not holds(condition, PROBLEM.init, PROBLEM)
    with pytest.raises(
        PddlSemanticError, match="'c1' of type 'car' where '\\(either place truck\\)'"
    ):
        parse_condition("(= (spot k1) c1)", PROBLEM)


def test_a_union_member_must_be_declared():
    with pytest.raises(PddlSemanticError, match="unknown type 'bus'"):
        parse_domain("(define (domain d) (:types car) (:predicates (p ?x - (either car bus))))")


def test_ground_semantics_respect_the_union():
    assert is_applicable(DOMAIN.actions["drive"], ("t1", "p1", "p2"), PROBLEM.init, PROBLEM)
    with pytest.raises(PddlSemanticError, match="cannot be \\?v - \\(either car truck\\)"):
        is_applicable(DOMAIN.actions["drive"], ("ferry", "p2", "p1"), PROBLEM.init, PROBLEM)
    some_car_at = parse_condition("(exists (?v - (either car truck)) (at ?v p2))", PROBLEM)
    assert not holds(some_car_at, PROBLEM.init, PROBLEM)  # only the ferry is there


def test_reachability_keeps_a_vehicle_that_is_no_car_or_truck_off_the_road():
    reach = relaxed_reachability(PROBLEM)
    assert reach.candidates("drive", 0, [None, None, None]) == {"c1", "t1"}
    assert reach.candidates("sail", 1, [None, None]) == {"p2", "i1"}
    assert reach.candidates("unload", 2, [None, None, None]) >= {"ferry", "i1"}
