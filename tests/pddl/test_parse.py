"""The corpus parses, round-trips through the writer, and the model answers correctly."""

import pytest

from services.pddl import (
    Fact,
    State,
    load_problem,
    parse_domain,
    parse_problem,
    write_domain,
    write_problem,
)
from tests.pddl.conftest import CORPUS, DATA


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_domain_round_trip(domains, name):
    domain = domains[name]
    assert parse_domain(write_domain(domain)) == domain


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_problem_round_trip(domains, name):
    problem = load_problem(DATA / CORPUS[name], domains[name])
    again = parse_problem(write_problem(problem), parse_domain(write_domain(domains[name])))
    assert again == problem


def test_type_used_before_its_declaration(domains):
    fetch = domains["fetch"]
    assert fetch.ancestors("cup") == {"cup", "vessel", "transportable", "object"}
    assert fetch.is_subtype("robot", "base")
    assert not fetch.is_subtype("base", "robot")


def test_type_with_two_parents(domains):
    household = domains["household"]
    assert household.types["vase"].parents == ("transportable", "base")
    problem = load_problem(DATA / "household-problem.pddl", household)
    assert "vase1" in problem.objects_of_type("base")
    assert "vase1" in problem.objects_of_type("transportable")
    assert problem.objects_of_type("furniture") == {"shelf-left", "couch-table"}


def test_constants_are_objects(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    assert problem.all_objects()["nowhere"] == "base"
    assert "nowhere" in problem.objects_of_type("base")
    assert "nowhere" not in problem.objects


def test_fluent_values_are_facts(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    assert problem.init.holds(Fact("position", ("cup01", "shelf02")))
    assert problem.init.value("position", ("cup01",)) == "shelf02"
    assert problem.init.value("position", ("table01",)) is None


def test_case_is_folded():
    domain = parse_domain("(DEFINE (Domain D) (:Predicates (P ?X)))")
    assert list(domain.predicates) == ["p"]


def test_state_helpers():
    state = State([Fact("position", ("c", "s1")), Fact("clear", ("a",))])
    moved = state.set_value("position", ("c",), "s2")
    assert moved.value("position", ("c",)) == "s2"
    assert state.value("position", ("c",)) == "s1"
    assert moved.facts_of("position") == {Fact("position", ("c", "s2"))}
    assert len(moved.set_value("position", ("c",), None)) == 1


def test_apply_lets_an_add_win_over_a_delete():
    fact = Fact("clear", ("a",))
    assert State([fact]).apply(add=[fact], delete=[fact]).holds(fact)
    assert State([fact]) == State([fact]).with_facts([fact])
    assert hash(State([fact])) == hash(State([fact]))
