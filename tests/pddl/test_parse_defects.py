"""Files that Fast Downward reads and refplan once refused (issue 14), and sections
that are refused by name rather than as unknown."""

import pytest

from services.pddl import (
    PddlSyntaxError,
    UnsupportedFeatureError,
    parse_domain,
    parse_problem,
)
from services.pddl.sexpr import Symbol, read


@pytest.mark.parametrize(
    "types", ["robot cart object xc - object loc - place", "loc - place robot cart object xc"]
)
def test_object_listed_among_the_types_without_a_parent(types):
    """tidybot lists ``object`` under itself; others list it untyped at the end."""
    domain = parse_domain(f"(define (domain d) (:types {types}))")
    assert domain.types["robot"].parents == ("object",)
    assert domain.types["object"].parents == ()
    assert domain.is_subtype("loc", "place")


def test_object_with_a_parent_is_still_refused():
    with pytest.raises(Exception, match="type 'object' cannot have a parent"):
        parse_domain("(define (domain d) (:types object - thing))")


def test_a_question_mark_starts_a_new_token():
    root = read("(at?x ?y)", "f")
    assert [s.text for s in root.items if isinstance(s, Symbol)] == ["at", "?x", "?y"]
    domain = parse_domain(
        "(define (domain d) (:types aircraft) (:predicates (in-air ?a - aircraft))"
        " (:action fly :parameters (?a - aircraft) :precondition (in-air?a) :effect (in-air ?a)))"
    )
    assert domain.actions["fly"].params[0].name == "?a"


def test_a_declaration_may_repeat_a_parameter_name():
    domain = parse_domain("(define (domain d) (:predicates (in ?obj ?obj) (at ?x - object ?x)))")
    assert domain.predicates["in"].arity == 2
    assert [p.name for p in domain.predicates["at"].params] == ["?x", "?x"]


def test_action_parameters_must_still_be_distinct():
    with pytest.raises(Exception, match="duplicate parameter '\\?x'"):
        parse_domain("(define (domain d) (:action a :parameters (?x ?x) :effect (and)))")


@pytest.mark.parametrize(
    "section", ["(:constraints (and))", "(:durative-action a)", "(:process p)", "(:event e)"]
)
def test_known_domain_sections_are_refused_by_name(section):
    with pytest.raises(UnsupportedFeatureError) as caught:
        parse_domain(f"(define (domain d) (:predicates (p)) {section})", filename="d.pddl")
    keyword = section.split()[0].strip("(")
    assert str(caught.value).startswith("d.pddl:1:38: ")
    assert f"section {keyword!r} is not supported" in str(caught.value)


@pytest.mark.parametrize("section", ["(:constraints (and))", "(:length (:serial 3))"])
def test_known_problem_sections_are_refused_by_name(section):
    domain = parse_domain("(define (domain d) (:predicates (p)))")
    with pytest.raises(UnsupportedFeatureError, match=r"^p\.pddl:1:\d+: section "):
        parse_problem(
            f"(define (problem q) (:domain d) (:init) (:goal (p)) {section})", domain, "p.pddl"
        )


def test_an_unknown_section_is_still_a_syntax_error():
    with pytest.raises(PddlSyntaxError, match="unknown section ':pedicates'"):
        parse_domain("(define (domain d) (:pedicates (p)))")
