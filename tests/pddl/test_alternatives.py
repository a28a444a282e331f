"""A condition's relaxed alternatives (services/pddl/alternatives.py), and the instances
of actions whose preconditions have several (services/pddl/disjunctive.py) against the
plain reference on random grids of the rover corpus domain."""

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.pddl import alternatives as alternatives_module
from services.pddl import disjunctive, parse_problem, relaxed_reachability
from services.pddl.alternatives import alternatives
from services.pddl.model import And, Atom, Equals, Exists, Not
from services.pddl.parser import parse_condition
from tests.pddl.features import load
from tests.pddl.plain import PlainReachability

ROVER = load("rover")
STATIC = frozenset({"above", "left-of", "rock", "water", "sand", "track", "clockwise"})


def _alternatives(text: str, variables: dict[str, str]):
    return alternatives(parse_condition(text, ROVER, variables=variables), STATIC)


def _atom(predicate: str, *args: str) -> Atom:
    return Atom(predicate, args)


CELLS = {"?a": "cell", "?b": "cell"}


def test_an_or_splits_into_its_parts():
    assert _alternatives("(and (free ?a) (or (above ?a ?b) (above ?b ?a)))", CELLS) == [
        (_atom("free", "?a"), _atom("above", "?a", "?b")),
        (_atom("free", "?a"), _atom("above", "?b", "?a")),
    ]


def test_a_part_that_relaxes_to_true_makes_the_or_true():
    # (free ?a) is changed by actions: its negation is relaxed to true, and so is the or.
    assert _alternatives("(and (rock ?b) (or (not (free ?a)) (above ?a ?b)))", CELLS) == [
        (_atom("rock", "?b"),)
    ]


def test_negations_are_pushed_inward():
    assert _alternatives("(not (or (rock ?a) (water ?a)))", CELLS) == [
        (Not(_atom("rock", "?a")), Not(_atom("water", "?a")))
    ]
    assert _alternatives("(imply (sand ?a) (free ?a))", CELLS) == [
        (Not(_atom("sand", "?a")),),
        (_atom("free", "?a"),),
    ]
    assert _alternatives("(not (imply (sand ?a) (rock ?a)))", CELLS) == [
        (_atom("sand", "?a"), Not(_atom("rock", "?a")))
    ]


def test_universals_relax_to_true_and_existentials_keep_their_parts():
    assert _alternatives("(forall (?c - cell) (free ?c))", {}) == [()]
    assert _alternatives("(not (exists (?c - cell) (rock ?c)))", {}) == [()]
    (only,) = _alternatives("(not (forall (?c - cell) (rock ?c)))", {})
    (exists,) = only
    assert isinstance(exists, Exists) and exists.body == And((Not(_atom("rock", "?c")),))


def test_an_empty_or_has_no_alternative_and_a_subsumed_one_is_dropped():
    assert _alternatives("(or)", {}) == []
    assert _alternatives("(or (rock ?a) (and (rock ?a) (sand ?a)))", CELLS) == [
        (_atom("rock", "?a"),)
    ]


def test_past_the_cap_the_widest_disjunction_relaxes_to_true(monkeypatch):
    monkeypatch.setattr(alternatives_module, "MAX_ALTERNATIVES", 3)
    found = _alternatives(
        "(and (or (rock ?a) (sand ?a)) (or (rock ?b) (sand ?b) (water ?b)))", CELLS
    )
    assert found == [(_atom("rock", "?a"),), (_atom("sand", "?a"),)]


def test_equalities_to_constants_stay_for_unification():
    found = _alternatives("(or (= ?d north) (= ?d south))", {"?d": "direction"})
    assert found == [(Equals("?d", "north"),), (Equals("?d", "south"),)]


def rover_problem(size: int, seed: int) -> str:
    """A random rover grid: cells r<i>c<j>, random free cells, tracks (some both ways),
    rock, water and sand, one or two rovers."""
    rng = random.Random(seed)
    cells = [f"r{i}c{j}" for i in range(size) for j in range(size)]
    init = [f"(above r{i}c{j} r{i + 1}c{j})" for i in range(size - 1) for j in range(size)]
    init += [f"(left-of r{i}c{j} r{i}c{j + 1})" for i in range(size) for j in range(size - 1)]
    names = {"n": "north", "e": "east", "s": "south", "w": "west"}
    init += [f"(clockwise {names[a]} {names[b]})" for a, b in zip("nesw", "eswn", strict=True)]
    rovers = [f"v{k}" for k in range(rng.randint(1, 2))]
    for rover in rovers:
        init += [
            f"(at {rover} {rng.choice(cells)})",
            f"(heading {rover} {names[rng.choice('nesw')]})",
        ]
    for cell in cells:
        for predicate, chance in (("free", 0.7), ("rock", 0.15), ("water", 0.15), ("sand", 0.3)):
            if rng.random() < chance:
                init.append(f"({predicate} {cell})")
    for _ in range(size):
        a, b = rng.sample(cells, 2)
        init.append(f"(track {a} {b})")
        if rng.random() < 0.5:
            init.append(f"(track {b} {a})")
    return (
        f"(define (problem rover-{size}-{seed}) (:domain rover)\n"
        f"  (:objects {' '.join(rovers)} - rover {' '.join(cells)} - cell)\n"
        f"  (:init {' '.join(init)}))\n"
    )


def _check(problem, rng: random.Random) -> None:
    ours = relaxed_reachability(problem)
    plain = PlainReachability(problem)
    assert set(ours.facts()) == plain.facts()
    objects = sorted(problem.all_objects())
    for name, action in problem.domain.actions.items():
        arity = len(action.params)
        assert ours.instance_count(name, [None] * arity) == len(plain.instances[name]), name
        for _ in range(6):
            chosen = [
                None if rng.random() < 0.4 else frozenset(rng.sample(objects, rng.randint(1, 5)))
                for _ in range(arity)
            ]
            expected = plain.within(name, chosen)
            assert ours.instance_count(name, chosen) == len(expected), (name, chosen)
            assert ours.instance_count(name, chosen, limit=2) == min(2, len(expected))
            assert ours.has_instance(name, chosen) == bool(expected)
            for index in range(arity):
                assert ours.candidates(name, index, chosen) == plain.candidates(
                    name, index, chosen
                ), (name, index, chosen)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(size=st.integers(min_value=2, max_value=4), seed=st.integers(0, 10_000))
def test_random_rover_grids_match_plain(size, seed):
    _check(parse_problem(rover_problem(size, seed), ROVER.domain), random.Random(seed))


@pytest.mark.parametrize("seed", range(3))
def test_counts_split_on_an_argument_past_the_term_budget(monkeypatch, seed):
    """With no inclusion-exclusion terms allowed, counts come from splitting alone."""
    monkeypatch.setattr(disjunctive, "MAX_TERMS", 0)
    _check(parse_problem(rover_problem(3, seed), ROVER.domain), random.Random(seed))
