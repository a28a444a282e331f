"""Invariants of menus on generated household worlds (random walks, visible seeds).

For every argument menu: entries are non-empty subsets of the candidates, which are
themselves reachable (``reach.candidates`` given the earlier choices); entries plus
``other`` cover the candidates; ``any`` denotes exactly the candidates; and the same walk
gives the same menus.
"""

from __future__ import annotations

import random
from functools import cache
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from services.goals import EntryKind, GoalMenu, Vocabulary
from services.goals.optimal import Target, greedy_steps, optimal_steps
from services.pddl import Domain, Problem, load_domain, parse_problem
from services.scenarios.household import generate

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"


@cache
def household() -> tuple[Domain, Vocabulary]:
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    return domain, Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)


@cache
def world(objects: int, seed: int) -> Problem:
    domain, _ = household()
    return parse_problem(generate(objects, seed).to_pddl(), domain)


def check_menu(session: GoalMenu) -> None:
    current = session.frame.current
    if current is None:
        return
    candidates = current.candidates
    action = session.action
    assert action is not None
    chosen = session._chosen(action, session.arguments[: current.index])
    reachable = session.world.objects(session.reach.candidates(action, current.index, chosen))
    assert candidates <= reachable
    covered = np.zeros(session.world.size, dtype=bool)
    for entry in session.entries:
        if entry.kind in (EntryKind.REFINE, EntryKind.OTHER):
            assert entry.objects, entry.label
            assert set(entry.objects) <= set(candidates.names())
            assert len(entry.objects) < len(candidates)
            covered |= session.world.objects(entry.objects).mask
        if entry.kind is EntryKind.ANY:
            assert entry.objects == candidates.names()
    assert (covered == candidates.mask).all()


def walk(problem: Problem, seed: int, steps: int) -> list[tuple]:
    _, vocabulary = household()
    session = GoalMenu(problem, vocabulary=vocabulary)
    rng = random.Random(seed)
    seen = []
    for _ in range(steps):
        entries = [e for e in session.entries if e.kind is not EntryKind.BACK]
        if session.is_complete or not entries:
            session.goal()
            break
        session.choose(rng.choice(entries).index)
        check_menu(session)
        seen.append(tuple((e.label, e.formula, e.objects) for e in session.entries))
    return seen


@settings(max_examples=15, deadline=None)
@given(
    objects=st.sampled_from([10, 25, 40]),
    world_seed=st.integers(0, 3),
    walk_seed=st.integers(0, 10_000),
)
def test_random_walks_keep_the_invariants(objects: int, world_seed: int, walk_seed: int) -> None:
    problem = world(objects, world_seed)
    assert walk(problem, walk_seed, 8) == walk(problem, walk_seed, 8)


@settings(max_examples=10, deadline=None)
@given(world_seed=st.integers(0, 3), pick=st.integers(0, 1000))
def test_optimal_never_exceeds_greedy(world_seed: int, pick: int) -> None:
    problem = world(25, world_seed)
    _, vocabulary = household()
    session = GoalMenu(problem, vocabulary=vocabulary)
    things = sorted(problem.objects_of_type("transportable"))
    tables = sorted(problem.objects_of_type("furniture"))
    target = Target(
        "drop",
        {"r": ["omnirob"], "t": [things[pick % len(things)]], "f": [tables[pick % len(tables)]]},
    )
    greedy = greedy_steps(session, target).steps
    optimal = optimal_steps(session, target).steps
    assert greedy is not None and optimal is not None
    assert optimal <= greedy
