"""The menu's wire forms: entry kinds are an enum that keeps its strings, entries carry
the keys that choose them, and every form published so far still decodes.

The forms themselves are held by ``tests/schemas/golden/goals.MenuView*.json`` (the first,
without keys; ``~3`` with them). ``golden/MenuView.keyed.json`` is a real view paired
with the table that publishes it (the grasp menu of the mini household, with its keys);
rewrite it with ``REFPLAN_WRITE_GOLDEN=1`` after a deliberate change of the menu.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest

from schemas.goals import CONTROL_KEYS, EntryKind, MenuChoose, MenuEntry, MenuOpen, MenuView
from services.goals.sessions import SessionTable
from services.pddl import Domain, Problem, parse_problem
from services.runtime.codec import DecodeError, decode, encode
from tests.goals.conftest import MINI_PROBLEM
from tests.goals_service.test_service import Rig

GOLDEN = Path(__file__).parent / "golden"
FIRST_FORM = Path(__file__).parents[1] / "schemas" / "golden" / "goals.MenuView.json"
KEYED_FORM = GOLDEN / "MenuView.keyed.json"
WIRE_KINDS = ("refine", "other", "any", "back", "action")


def entry_json(**fields: object) -> bytes:
    return msgspec.json.encode({"label": "l", "formula": "f", "objects": [], **fields})


@pytest.mark.parametrize("kind", WIRE_KINDS)
def test_each_kind_decodes_from_the_string_it_always_had(kind: str) -> None:
    entry = decode(entry_json(kind=kind), MenuEntry)
    assert entry.kind is EntryKind(kind) and entry.kind == kind
    assert msgspec.json.decode(encode(entry))["kind"] == kind


def test_the_kinds_are_the_five_of_the_wire() -> None:
    assert tuple(k.value for k in EntryKind) == WIRE_KINDS


@pytest.mark.parametrize("misspelled", ["refnie", "Back", "", "s"])
def test_a_misspelled_kind_is_refused_naming_where_and_what(misspelled: str) -> None:
    view = msgspec.json.decode(FIRST_FORM.read_bytes())
    view["entries"][0]["kind"] = misspelled
    with pytest.raises(
        DecodeError, match=rf"enum value '{misspelled}' - at `\$.entries\[0\].kind`"
    ):
        decode(msgspec.json.encode(view), MenuView)


def test_the_first_published_form_decodes_without_keys() -> None:
    view = decode(FIRST_FORM.read_bytes(), MenuView)
    assert view.entries[0].kind is EntryKind.REFINE and view.entries[0].key == ""
    assert decode(entry_json(), MenuEntry).kind is EntryKind.REFINE, "kind defaults to refine"


def test_the_keyed_form_is_what_the_table_publishes(table: SessionTable) -> None:
    table.open()
    view = table.choose("s1", "grasp")
    if os.environ.get("REFPLAN_WRITE_GOLDEN"):
        GOLDEN.mkdir(exist_ok=True)
        KEYED_FORM.write_bytes(msgspec.json.format(encode(view)) + b"\n")
    assert KEYED_FORM.exists(), f"run with REFPLAN_WRITE_GOLDEN=1 once, commit {KEYED_FORM}"
    assert decode(KEYED_FORM.read_bytes(), MenuView) == view
    keys = [e.key for e in view.entries]
    assert keys == ["with juice", "with water", ":other", ":any", ":back"]


@pytest.fixture
def clashing_rig(domain: Domain) -> Iterator[Rig]:
    """The goals service on the mini household with furniture called ``back``, ``any``."""
    text = MINI_PROBLEM.read_text().replace("table", "back").replace("shelf", "any")
    problem: Problem = parse_problem(text, domain, "<clashing>")
    rig = Rig(SessionTable(problem))
    yield rig
    rig.close()


def test_over_the_bus_objects_go_by_label_and_controls_by_key(clashing_rig: Rig) -> None:
    clashing_rig.request(MenuOpen(session_id="k"))
    view = clashing_rig.request(MenuChoose(session_id="k", entry="approach"))
    assert [(e.kind, e.label, e.key) for e in view.entries] == [
        (EntryKind.REFINE, "any", "any"),
        (EntryKind.REFINE, "back", "back"),
        (EntryKind.ANY, "any", CONTROL_KEYS[EntryKind.ANY]),
        (EntryKind.BACK, "back", CONTROL_KEYS[EntryKind.BACK]),
    ]
    furniture = clashing_rig.request(MenuChoose(session_id="k", entry="back"))
    assert furniture.complete and furniture.goal is not None
    assert furniture.goal.arguments[1].objects == ("back",)
    again = clashing_rig.request(MenuChoose(session_id="k", entry=":back"))
    assert again == view
    every = clashing_rig.request(MenuChoose(session_id="k", entry=":any"))
    assert every.goal is not None and every.goal.arguments[1].objects == ("any", "back")
