"""A reference written as a PDDL condition on ?x (what goals carry over the wire, for
re-evaluation) holds for exactly the objects the reference denotes.

Checked on every refining entry of seeded random menu walks over generated worlds, with
services.pddl's ground semantics against the menu's own denotation."""

from __future__ import annotations

import random

import pytest

from services.goals import EntryKind
from services.goals.conditions import FREE_VARIABLE, reference_condition
from services.pddl.parser import parse_condition
from services.pddl.semantics import holds
from services.pddl.writer import write_condition
from tests.properties.worlds import MENU_WORLDS, MOVED_WORLDS, disturbed_state, session, world

_PICKS = (EntryKind.REFINE, EntryKind.OTHER, EntryKind.ANY)


def check_entries(menu, problem, state) -> int:
    current = menu.frame.current
    candidates = sorted(current.candidates.names())
    planned = problem.with_init(state)
    checked = 0
    for entry in menu.menu.entries:
        if entry.kind not in (EntryKind.REFINE, EntryKind.OTHER) or entry.reference is None:
            continue
        condition = reference_condition(entry.reference, problem.domain)
        # Through text and back, as it travels: the writer and parser agree on it.
        text = write_condition(condition)
        parsed = parse_condition(text, problem, "<entry>", {FREE_VARIABLE: "object"})
        assert parsed == condition, text
        satisfied = {o for o in candidates if holds(condition, state, planned, {FREE_VARIABLE: o})}
        assert satisfied == set(entry.objects), (entry.formula, text)
        checked += 1
    return checked


def walk(problem, state, rng) -> int:
    checked = 0
    for action in session(problem, state).actions():
        menu = session(problem, state)
        menu.choose(action)
        while not menu.is_complete:
            checked += check_entries(menu, problem, state)
            menu.choose(rng.choice([e for e in menu.menu.entries if e.kind in _PICKS]))
    return checked


@pytest.mark.parametrize(("objects", "seed"), MENU_WORLDS)
def test_conditions_denote_what_references_denote(objects: int, seed: int) -> None:
    problem = world(objects, seed)
    assert walk(problem, problem.init, random.Random(seed)) > 0


@pytest.mark.parametrize(("objects", "seed"), MOVED_WORLDS)
def test_conditions_denote_what_references_denote_in_rearranged_worlds(
    objects: int, seed: int
) -> None:
    problem = world(objects, seed)
    rng = random.Random(seed)
    state = disturbed_state(problem, rng)
    assert walk(problem, state, rng) > 0
