"""The session table without the bus: ids, choices, views, rebases onto new worlds."""

from __future__ import annotations

import pytest

from services.goals import Vocabulary
from services.goals.reachability import relaxed
from services.goals.sessions import (
    NO_REVISION,
    BadChoice,
    BadSessionId,
    SessionTable,
    TooManySessions,
    UnknownSession,
)
from services.pddl import Problem, State


def labels(view) -> list[str]:
    return [e.label for e in view.entries]


def without_positions_of(problem: Problem, *objects: str) -> State:
    return State(
        f for f in problem.init if not (f.predicate == "position" and f.args[0] in objects)
    )


def test_ids_are_assigned_in_order_of_opening_around_given_ones(table: SessionTable) -> None:
    assert table.open("s2").session_id == "s2"
    assert [table.open().session_id for _ in range(2)] == ["s1", "s3"]
    assert table.open("kiosk-1").session_id == "kiosk-1"
    assert table.session_ids == ("s2", "s1", "s3", "kiosk-1")


def test_reopening_an_open_id_returns_it_unchanged(table: SessionTable) -> None:
    table.open("a")
    chosen = table.choose("a", "grasp")
    assert table.open("a") == chosen


@pytest.mark.parametrize("bad", ["a/b", "s*", "x y", "$x", "what?"])
def test_session_ids_must_be_key_chunks(table: SessionTable, bad: str) -> None:
    with pytest.raises(BadSessionId, match="not a key chunk"):
        table.open(bad)


def test_the_table_is_bounded(problem: Problem, vocabulary: Vocabulary) -> None:
    table = SessionTable(problem, vocabulary, max_sessions=2)
    table.open()
    table.open()
    with pytest.raises(TooManySessions, match="2 sessions are open"):
        table.open()
    table.close("s1")
    assert table.open().session_id == "s3"


def test_a_view_is_the_menu_with_its_revision(table: SessionTable) -> None:
    view = table.open()
    assert view.revision == NO_REVISION and view.title == "what should the robot do?"
    assert labels(view) == ["approach", "drop", "grasp", "move"]
    assert {e.kind for e in view.entries} == {"action"}
    view = table.choose("s1", "grasp")
    water = view.entries[1]
    assert (water.label, water.kind, water.objects) == ("with water", "refine", ("cup1", "cup3"))
    assert water.formula == "transportable(x) ∧ contains(x, water)"
    assert labels(view)[-2:] == ["any", "back"] and not view.complete and view.goal is None


def test_a_complete_view_carries_the_wire_goal(table: SessionTable) -> None:
    table.open()
    for choice in ("grasp", "1", "on the table"):
        view = table.choose("s1", choice)
    assert view.complete and view.goal is not None
    assert view.goal.action == "grasp"
    assert view.goal.pddl == "(= (position cup1) robby)"
    robot, cup, base = view.goal.arguments
    assert robot.objects == ("robby",)
    assert (cup.objects, cup.words) == (("cup1",), "the cup with water on the table")
    assert len(base.objects) > 1  # ?b is not in grasp's effects: left to the planner


def test_bad_choices_name_the_choice_and_the_valid_entries(table: SessionTable) -> None:
    table.open()
    with pytest.raises(BadChoice) as error:
        table.choose("s1", "teleport")
    assert error.value.choice == "teleport"
    assert error.value.valid == ("0:approach", "1:drop", "2:grasp", "3:move")
    assert "session 's1'" in str(error.value) and "2:grasp" in str(error.value)
    with pytest.raises(BadChoice, match="no entry with this index"):
        table.choose("s1", "17")
    with pytest.raises(BadChoice, match="nothing to go back to"):
        table.back("s1")


def test_unknown_sessions_are_named_with_the_open_ones(table: SessionTable) -> None:
    table.open()
    for call in (table.choose, lambda s, *_: table.back(s), lambda s, *_: table.close(s)):
        with pytest.raises(UnknownSession, match=r"no open session 'nope' \(open: s1\)"):
            call("nope", "0")


def test_back_restores_the_previous_menu(table: SessionTable) -> None:
    first = table.open()
    table.choose("s1", "grasp")
    assert table.back("s1") == first


def test_close_returns_the_last_view_and_forgets_the_session(table: SessionTable) -> None:
    table.open()
    view = table.choose("s1", "grasp")
    last = table.close("s1")
    assert last.closed and last.title == view.title and last.entries == view.entries
    assert table.session_ids == ()
    with pytest.raises(UnknownSession):
        table.choose("s1", "0")


def test_a_new_revision_rebases_every_session_in_order(
    table: SessionTable, problem: Problem
) -> None:
    table.open()
    table.open()
    table.choose("s2", "grasp")
    table.choose("s2", "with water")
    views = table.update(without_positions_of(problem, "cup1", "cup3"), revision=4, stamp_ns=9)
    assert [v.session_id for v in views] == ["s1", "s2"]
    assert all(v.revision == 4 and v.stamp_ns == 9 for v in views)
    assert views[0].dropped == ()
    assert views[1].dropped == ("?t: a cup with water [cup1, cup3]",)
    # Refined afresh among what can still be grasped.
    assert views[1].entries[-2].objects == ("bottle1", "cup2", "rose")
    # The drop is shown until the user moves on.
    assert table.open("s2").dropped == views[1].dropped
    assert table.choose("s2", "any").dropped == ()


def test_an_action_without_instances_sends_the_session_to_the_action_menu(
    table: SessionTable, problem: Problem
) -> None:
    table.open()
    table.choose("s1", "grasp")
    state = State(f for f in problem.init if f.predicate != "position")
    (view,) = table.update(state, revision=1)
    assert view.dropped == ("action grasp",)
    assert view.title == "what should the robot do?" and "grasp" not in labels(view)


def test_the_same_revision_again_changes_nothing(table: SessionTable, problem: Problem) -> None:
    table.open()
    assert len(table.update(problem.init, revision=0)) == 1
    assert table.update(without_positions_of(problem, "cup1"), revision=0) == []


def test_sessions_open_on_the_latest_world(table: SessionTable, problem: Problem) -> None:
    table.update(without_positions_of(problem, "cup1", "cup3"), revision=2)
    table.open()
    view = table.choose("s1", "grasp")
    assert view.revision == 2
    assert view.entries[-2].objects == ("bottle1", "cup2", "rose")


def test_reachability_is_computed_once_per_revision(
    problem: Problem, vocabulary: Vocabulary
) -> None:
    calls: list[int] = []

    def counting(problem: Problem, state: State):
        calls.append(len(state))
        return relaxed(problem, state)

    table = SessionTable(problem, vocabulary, reachability=counting)
    for _ in range(3):
        table.open()
    assert len(calls) == 1
    table.update(without_positions_of(problem, "cup2"), revision=1)
    assert len(calls) == 2


def test_a_new_revision_with_the_same_facts_only_restamps(
    table: SessionTable, problem: Problem
) -> None:
    table.open()
    before = table.choose("s1", "grasp")
    table.choose("s1", "with water")
    (view,) = table.update(problem.init, revision=3)
    assert view.revision == 3 and view.dropped == ()
    assert view.title == table.view("s1").title != before.title
    assert "a cup with water" in view.title  # not reworded by a rebase
