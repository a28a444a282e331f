"""Every menu entry's key chooses exactly that entry, and only controls have reserved keys.

Checked on every menu of seeded random walks (root, argument and complete menus) through
every action of generated worlds, in their initial and in rearranged states.
"""

from __future__ import annotations

import random

import pytest

from schemas.goals import CONTROL_KEY_PREFIX, CONTROL_KEYS
from services.goals import EntryKind, GoalMenu
from services.goals.choices import resolve
from tests.properties.worlds import MENU_WORLDS, MOVED_WORLDS, disturbed_state, session, world

WALKS_PER_ACTION = 2
_PICKS = (EntryKind.REFINE, EntryKind.OTHER, EntryKind.ANY)


def check_keys(menu: GoalMenu) -> int:
    entries = menu.menu.entries
    assert len({e.key for e in entries}) == len(entries), [e.key for e in entries]
    for entry in entries:
        assert resolve(entries, entry.key) is entry, (entry.key, entry.label)
        if entry.kind in CONTROL_KEYS:
            assert entry.key == CONTROL_KEYS[entry.kind]
        else:
            assert not entry.key.startswith(CONTROL_KEY_PREFIX), entry.key
            assert entry.key in (entry.label, str(entry.index))
    return len(entries)


def walk(problem, state, rng: random.Random) -> int:
    checked = check_keys(session(problem, state))
    for action in session(problem, state).actions():
        for _ in range(WALKS_PER_ACTION):
            menu = session(problem, state)
            menu.choose(action)
            while True:
                checked += check_keys(menu)
                if menu.is_complete:
                    break
                picks = [e for e in menu.menu.entries if e.kind in _PICKS]
                menu.choose(rng.choice(picks).key)
    return checked


@pytest.mark.parametrize(("objects", "seed"), MENU_WORLDS)
def test_keys_choose_their_entries(objects: int, seed: int) -> None:
    problem = world(objects, seed)
    assert walk(problem, problem.init, random.Random(seed)) > 0


@pytest.mark.parametrize(("objects", "seed"), MOVED_WORLDS)
def test_keys_choose_their_entries_in_rearranged_worlds(objects: int, seed: int) -> None:
    problem = world(objects, seed)
    rng = random.Random(seed)
    state = disturbed_state(problem, rng)
    assert walk(problem, state, rng) > 0
