"""Every menu entry denotes exactly the candidates its formula describes in the state.

Checked on seeded random walks through every action's menus of generated worlds, against
the naive reading of references in :mod:`tests.properties.semantics`.
"""

from __future__ import annotations

import random

import pytest

from services.goals import EntryKind
from tests.properties.semantics import denotes
from tests.properties.worlds import MENU_WORLDS, MOVED_WORLDS, disturbed_state, session, world

WALKS_PER_ACTION = 3
_PICKS = (EntryKind.REFINE, EntryKind.OTHER, EntryKind.ANY)


def check_menu(menu, problem) -> int:
    """Assert the entry rules on the current argument menu; the number of entries seen."""
    state = menu.state
    current = menu.frame.current
    candidates = set(current.candidates.names())
    assert candidates, "an argument menu with no candidates"
    assert all(denotes(current.reference, o, problem, state) for o in candidates), (
        f"{current.reference.formula()} does not hold for all of {sorted(candidates)}"
    )
    covered: set[str] = set()
    entries = menu.menu.entries
    for entry in entries:
        if entry.kind in (EntryKind.REFINE, EntryKind.OTHER):
            expected = {o for o in candidates if denotes(entry.reference, o, problem, state)}
            assert set(entry.objects) == expected, (entry.label, entry.formula)
            assert entry.objects, f"empty entry {entry.label!r} offered"
            covered |= expected
        elif entry.kind is EntryKind.ANY:
            assert set(entry.objects) == candidates
    assert covered == candidates, f"candidates in no entry: {sorted(candidates - covered)}"
    assert {e.kind for e in entries} >= {EntryKind.ANY, EntryKind.BACK}
    return len(entries)


def walk_all_actions(problem, state, rng) -> int:
    """Seeded random walks through every action's menus; entries checked."""
    checked = 0
    for action in session(problem, state).actions():
        for _ in range(WALKS_PER_ACTION):
            menu = session(problem, state)
            menu.choose(action)
            while not menu.is_complete:
                checked += check_menu(menu, problem)
                menu.choose(rng.choice([e for e in menu.menu.entries if e.kind in _PICKS]))
    return checked


@pytest.mark.parametrize(("objects", "seed"), MENU_WORLDS)
def test_every_entry_denotes_exactly_its_formula(objects, seed):
    problem = world(objects, seed)
    assert walk_all_actions(problem, problem.init, random.Random(seed)) > 0


@pytest.mark.parametrize(("objects", "seed"), MOVED_WORLDS)
def test_entries_denote_their_formulas_in_rearranged_worlds(objects, seed):
    problem = world(objects, seed)
    rng = random.Random(seed)
    state = disturbed_state(problem, rng)
    assert state != problem.init
    assert walk_all_actions(problem, state, rng) > 0
