"""Derived predicates (``:derived``), on the power domain of the feature corpus."""

import pytest

from services.pddl import Fact, PddlSemanticError, parse_domain, parse_problem, relaxed_reachability
from services.pddl.axioms import stratify
from services.pddl.parser import parse_condition
from services.pddl.semantics import holds, is_applicable, successor
from tests.pddl.features import load

PROBLEM = load("power")
DOMAIN = PROBLEM.domain


def _after(*steps: tuple[str, ...]):
    state = PROBLEM.init
    for name, *args in steps:
        state = successor(DOMAIN.actions[name], args, state, PROBLEM)
    return state


def _holds(text, state):
    return holds(parse_condition(text, PROBLEM), state, PROBLEM)


def test_axioms_are_read_and_stratified():
    assert DOMAIN.derived_predicates() == {"powered", "lit", "dark"}
    strata = [{a.predicate for a in level} for level in stratify(DOMAIN.axioms)]
    assert strata == [{"powered", "lit"}, {"dark"}]


def test_derived_atoms_follow_the_state():
    assert _holds("(powered g)", PROBLEM.init)
    assert not _holds("(powered s1)", PROBLEM.init)
    assert _holds("(and (dark hall) (dark attic))", PROBLEM.init)
    state = _after(("close", "g", "s1"), ("close", "s1", "s2"), ("close", "s2", "l2"))
    assert _holds("(and (powered s2) (lit l2) (not (lit l1)) (not (dark hall)))", state)
    assert not is_applicable(DOMAIN.actions["sign-off"], ("hall",), state, PROBLEM)
    state = successor(DOMAIN.actions["close"], ("s1", "l1"), state, PROBLEM)
    assert is_applicable(DOMAIN.actions["sign-off"], ("hall",), state, PROBLEM)
    # Opening the first switch cuts off everything behind it.
    state = successor(DOMAIN.actions["open"], ("g", "s1"), state, PROBLEM)
    assert _holds("(and (dark hall) (not (powered l1)) (not (powered s2)))", state)
    assert Fact("powered", ("g",)) not in state  # derived atoms are never stored


def test_a_stored_derived_atom_is_ignored():
    forged = PROBLEM.init.with_facts([Fact("lit", ("l4",))])
    assert not _holds("(lit l4)", forged)


def test_reachability_derives_atoms_when_their_bodies_are_reachable():
    reach = relaxed_reachability(PROBLEM)
    assert reach.holds(Fact("lit", ("l3",)))
    assert not reach.holds(Fact("lit", ("l4",)))  # no wire reaches it
    assert reach.holds(Fact("dark", ("attic",)))


HEAD = "(define (domain d) (:predicates (p ?x) (q ?x) (r ?x))"


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            "(:derived (p ?x) (not (q ?x))) (:derived (q ?x) (p ?x))",
            "cannot be stratified: 'p', 'q' depend on each other through a negation",
        ),
        (
            "(:derived (p ?x) (forall (?y) (p ?y)))",
            "cannot be stratified: 'p' depend",
        ),
        ("(:derived (s ?x) (q ?x))", "undeclared derived predicate 's'"),
        ("(:derived (p ?x ?y) (q ?x))", "'p' takes 1 arguments, got 2"),
        ("(:derived (p ?x) (q ?y))", "undeclared variable '\\?y'"),
        (
            "(:derived (p ?x) (q ?x)) (:action a :parameters (?x) :effect (p ?x))",
            "action 'a' changes the derived predicate 'p'",
        ),
    ],
)
def test_faulty_axioms_are_refused(body, message):
    with pytest.raises(PddlSemanticError, match=message) as caught:
        parse_domain(f"{HEAD} {body})", filename="d.pddl")
    assert caught.value.location is not None


def test_a_positive_recursion_is_stratified():
    domain = parse_domain(f"{HEAD} (:derived (p ?x) (or (q ?x) (exists (?y) (p ?y)))))")
    assert len(stratify(domain.axioms)) == 1


def test_a_derived_atom_in_init_is_refused():
    domain = parse_domain(f"{HEAD} (:derived (p ?x) (q ?x)))")
    with pytest.raises(PddlSemanticError, match="derived atom \\(p a\\) in :init"):
        parse_problem("(define (problem t) (:domain d) (:objects a) (:init (p a)))", domain)
