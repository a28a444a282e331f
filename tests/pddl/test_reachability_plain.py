"""Factorised relaxed reachability against the plain tuple-based reference
(:mod:`tests.pddl.plain`) on random worlds and states: the same facts, instance counts,
candidates and instance tests under random argument sets. Seeds are test arguments, so a
falsifying example names its world."""

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.pddl import Fact, load_problem, parse_problem, relaxed_reachability
from tests.pddl.conftest import CORPUS, DATA
from tests.pddl.plain import PlainReachability
from tests.pddl.worlds import household_problem

FIXTURES = [HealthCheck.function_scoped_fixture]


def _check_against_plain(problem, state, rng: random.Random) -> None:
    ours = relaxed_reachability(problem, state)
    plain = PlainReachability(problem, state)
    facts = plain.facts()
    assert set(ours.facts()) == facts
    assert ours.fact_count() == len(facts)
    for fact in rng.sample(sorted(facts, key=str), min(20, len(facts))):
        assert ours.holds(fact)
        assert fact.args in ours.args_of(fact.predicate)
    objects = sorted(problem.all_objects())
    for name, action in problem.domain.actions.items():
        arity = len(action.params)
        free = [None] * arity
        assert ours.instance_count(name, free) == len(plain.instances[name]), name
        for _ in range(4):
            chosen = [
                None
                if rng.random() < 0.4
                else frozenset(rng.sample(objects, rng.randint(1, min(4, len(objects)))))
                for _ in range(arity)
            ]
            expected = plain.within(name, chosen)
            assert ours.instance_count(name, chosen) == len(expected), (name, chosen)
            assert ours.instance_count(name, chosen, limit=2) == min(2, len(expected))
            assert ours.has_instance(name, chosen) == bool(expected), (name, chosen)
            for index in range(arity):
                assert ours.candidates(name, index, chosen) == plain.candidates(
                    name, index, chosen
                ), (name, index, chosen)


def _dropped(problem, rng: random.Random):
    """The initial state less a random fifth of its facts."""
    facts = sorted(problem.init, key=str)
    return problem.init.without_facts(f for f in facts if rng.random() < 0.2)


@settings(max_examples=10, deadline=None, suppress_health_check=FIXTURES)
@given(objects=st.integers(min_value=3, max_value=10), seed=st.integers(0, 10_000))
def test_random_households_match_plain(domains, objects, seed):
    problem = parse_problem(household_problem(objects, seed), domains["household"])
    rng = random.Random(seed)
    _check_against_plain(problem, problem.init, rng)
    _check_against_plain(problem, _dropped(problem, rng), rng)


@pytest.mark.parametrize("name", sorted(CORPUS))
@pytest.mark.parametrize("seed", range(5))
def test_corpus_states_match_plain(domains, name, seed):
    problem = load_problem(DATA / CORPUS[name], domains[name])
    rng = random.Random(seed)
    _check_against_plain(problem, _dropped(problem, rng), rng)


def knots_problem(nodes: int, seed: int) -> str:
    """A random problem of the knots domain (tests/pddl/data/knots-domain.pddl)."""
    rng = random.Random(seed)
    names = [f"n{i}" for i in range(nodes)]
    every = ["hub", *names]
    init = [f"(edge {a} {b})" for a in every for b in every if rng.random() < 0.25]
    init += [f"(blocked {a} {b})" for a in every for b in every if rng.random() < 0.2]
    init += [f"(mark {a})" for a in every if rng.random() < 0.2]
    init += [f"(paint {a} {c})" for a in every for c in ("red", "blue") if rng.random() < 0.2]
    init += ["(ready)"] if rng.random() < 0.7 else []
    return (
        f"(define (problem knots-{nodes}-{seed}) (:domain knots)\n"
        f"  (:objects {' '.join(names)} - node red blue - colour)\n"
        f"  (:init {' '.join(init)}))\n"
    )


@pytest.fixture(scope="module")
def knots():
    from services.pddl import load_domain

    return load_domain(DATA / "knots-domain.pddl")


@settings(max_examples=40, deadline=None, suppress_health_check=FIXTURES)
@given(nodes=st.integers(min_value=1, max_value=5), seed=st.integers(0, 10_000))
def test_random_knots_match_plain(knots, nodes, seed):
    problem = parse_problem(knots_problem(nodes, seed), knots)
    _check_against_plain(problem, problem.init, random.Random(seed))


KNOTS_TRIANGLE = """(define (problem triangle) (:domain knots)
  (:objects a b c - node red blue - colour)
  (:init (ready) (edge a b) (edge b c) (edge c a) (edge hub a) (paint a red) (blocked b c)))"""


@pytest.mark.parametrize(
    ("fact", "reachable"),
    [
        (Fact("mark", ("c",)), True),  # the cycle a-b-c
        (Fact("seen", ("a", "b")), True),
        (Fact("paint", ("c", "red")), True),  # through the existential ?y
        (Fact("pair", ("a", "a")), True),  # a repeated variable in and out
        (Fact("pair", ("a", "nobody")), False),
        (Fact("edge", ("a", "hub")), True),  # a constant in the body
    ],
)
def test_knots_by_hand(knots, fact, reachable):
    reach = relaxed_reachability(parse_problem(KNOTS_TRIANGLE, knots))
    assert reach.holds(fact) == reachable
    assert reach.instance_count("start", []) == 1
    assert "c" not in reach.candidates("step", 1, [frozenset({"b"}), None])  # blocked
