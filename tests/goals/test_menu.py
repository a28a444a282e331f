"""Menu sessions on the mini household with real relaxed reachability (golden menus)."""

from __future__ import annotations

import pytest

from services.goals import (
    ActionImpossible,
    ChoiceError,
    ChoiceImpossible,
    ChoiceKept,
    ChoiceNarrowed,
    EntryKind,
    GoalMenu,
    SessionError,
    Settled,
    TypedReachability,
    Vocabulary,
)
from services.pddl import Problem, State


def labels(menu: GoalMenu) -> list[str]:
    return [e.label for e in menu.entries]


def objects_by_label(menu: GoalMenu) -> dict[str, tuple[str, ...]]:
    return {e.label: e.objects for e in menu.entries}


def test_root_lists_the_reachable_actions(session: GoalMenu) -> None:
    assert labels(session) == ["approach", "drop", "grasp", "move"]
    assert all(e.kind is EntryKind.ACTION for e in session.entries)
    assert session.menu.title == "what should the robot do?"


def test_an_unreachable_action_is_not_offered(problem: Problem, vocabulary: Vocabulary) -> None:
    # With nothing anywhere, nothing can be grasped, so nothing can be dropped either.
    state = State(f for f in problem.init if f.predicate != "position")
    session = GoalMenu(problem, state, vocabulary=vocabulary)
    assert labels(session) == ["approach", "move"]


def test_golden_grasp_menu(session: GoalMenu) -> None:
    session.choose("grasp")
    menu = session.menu
    assert menu.title == "grasp: the robot; a transportable; some furniture"
    assert menu.formula == "grasp(robby, transportable(x), furniture(x))"
    rows = [(e.kind.value, e.label, e.formula, e.objects) for e in menu.entries]
    assert rows == [
        ("refine", "with juice", "transportable(x) ∧ contains(x, juice)", ("bottle1", "cup2")),
        ("refine", "with water", "transportable(x) ∧ contains(x, water)", ("cup1", "cup3")),
        ("other", "other", "transportable(x) ∧ ¬∃y contains(x, y)", ("rose",)),
        ("any", "any", "transportable(x)", ("bottle1", "cup1", "cup2", "cup3", "rose")),
        ("back", "back", "", ()),
    ]
    assert [e.words for e in menu.entries[:3]] == [
        "a vessel with juice",
        "a cup with water",
        "the flower without contains",
    ]


def test_single_candidates_are_filled_and_unmentioned_parameters_left_open(
    session: GoalMenu,
) -> None:
    session.choose("grasp")
    robot, thing = session.arguments  # later parameters are opened when reached
    assert robot.settled is Settled.AUTO and robot.candidates.names() == ("robby",)
    assert thing.settled is None  # being refined
    session.choose("with water")
    session.choose("on the table")
    assert session.arguments[2].settled is Settled.OPEN  # grasp's effects never name ?b


def test_refinement_until_unique_gives_the_goal(session: GoalMenu) -> None:
    session.choose("grasp")
    session.choose("with water")
    assert objects_by_label(session) == {
        "on the shelf": ("cup3",),
        "on the table": ("cup1",),
        "any": ("cup1", "cup3"),
        "back": (),
    }
    session.choose("on the table")
    assert session.is_complete
    goal = session.goal()
    assert goal.action == "grasp"
    assert goal.pddl == "(= (position cup1) robby)"
    assert goal.arguments[1].words == "the cup with water on the table"  # as refined
    assert goal.bindings is not None
    assert {b[:2] for b in goal.bindings} == {("robby", "cup1")}
    assert goal.binding_count == len(goal.bindings)


def test_other_takes_the_objects_lacking_the_attribute(session: GoalMenu) -> None:
    session.choose("grasp")
    session.choose("other")
    assert session.is_complete
    assert session.goal().arguments[1].objects == ("rose",)


def test_any_accepts_the_whole_set_and_leaves_the_choice_to_the_planner(session: GoalMenu) -> None:
    session.choose("grasp")
    session.any()
    assert session.is_complete
    goal = session.goal()
    # Every transportable is acceptable, so the type alone restricts ?t: no choice facts.
    assert goal.pddl == "(exists (?t - transportable) (= (position ?t) robby))"
    assert goal.compiled.facts == ()


def test_a_proper_subset_is_compiled_with_a_choice_predicate(session: GoalMenu) -> None:
    session.choose("grasp")
    session.choose("with water")
    session.choose("a")
    goal = session.goal()
    assert goal.pddl == (
        "(exists (?t - transportable) (and (choice-grasp-t ?t) (= (position ?t) robby)))"
    )
    assert [str(f) for f in goal.compiled.facts] == [
        "(choice-grasp-t cup1)",
        "(choice-grasp-t cup3)",
    ]
    assert goal.task(session.problem).problem_text.count("choice-grasp-t") >= 3


def test_back_restores_the_previous_menu(session: GoalMenu) -> None:
    session.choose("grasp")
    first = labels(session)
    session.choose("with water")
    session.choose("b")
    assert labels(session) == first
    session.back()
    assert session.depth == 0 and labels(session)[0] == "approach"
    with pytest.raises(ChoiceError, match="nothing to go back to"):
        session.back()


def test_choices_by_index_label_and_alias(session: GoalMenu) -> None:
    session.choose(2)  # grasp
    session.choose("1")  # with water
    assert session.arguments[1].candidates.names() == ("cup1", "cup3")
    session.choose("ON THE TABLE")
    assert session.is_complete


def test_a_bad_choice_names_itself_and_the_valid_entries(session: GoalMenu) -> None:
    with pytest.raises(ChoiceError) as error:
        session.choose("fly")
    assert error.value.choice == "fly"
    assert error.value.valid == ("0:approach", "1:drop", "2:grasp", "3:move")
    with pytest.raises(ChoiceError, match="no entry with this index"):
        session.choose(9)


def test_goal_before_completion_is_an_error(session: GoalMenu) -> None:
    session.choose("grasp")
    with pytest.raises(SessionError):
        session.goal()


def test_sessions_are_deterministic(problem: Problem, vocabulary: Vocabulary) -> None:
    def walk() -> list[tuple]:
        session = GoalMenu(problem, vocabulary=vocabulary)
        seen = []
        for choice in ("drop", 0, 0, "any"):
            session.choose(choice)
            seen.append(tuple((e.label, e.formula, e.objects) for e in session.entries))
        return seen

    assert walk() == walk()


def test_typed_reachability_ignores_preconditions(problem: Problem, vocabulary: Vocabulary) -> None:
    state = State(f for f in problem.init if f.predicate != "position")
    session = GoalMenu(
        problem, state, vocabulary=vocabulary, reachability=TypedReachability(problem)
    )
    assert labels(session) == ["approach", "drop", "grasp", "move"]


# --- rebase -------------------------------------------------------------------------------


def test_rebase_keeps_the_chosen_objects_and_rewords_them(
    session: GoalMenu, problem: Problem
) -> None:
    session.choose("grasp")
    session.choose("with water")
    state = problem.init.set_value("contains", ("cup3",), "juice")
    report = session.rebase(state)
    assert report.outcomes == (ChoiceKept("?t", ("cup1", "cup3")),)
    assert report.ok
    current = session.arguments[1]
    assert current.candidates.names() == ("cup1", "cup3")
    # The old description ("with water") no longer fits cup3; the new one fits both.
    assert current.reference.formula() == "cup(x) ∧ colored(x, red)"
    assert objects_by_label(session)["with juice"] == ("cup3",)
    # Back goes to the menu the choice was made in, rebuilt in the new world: water and
    # juice no longer split the things better than their types do (a tie the type wins).
    session.back()
    assert labels(session) == ["bottle", "cup", "flower", "any", "back"]


def test_rebase_reports_narrowed_choices(session: GoalMenu, problem: Problem) -> None:
    session.choose("grasp")
    session.choose("with water")
    state = State(f for f in problem.init if f.args[:1] != ("cup3",) or f.predicate != "position")
    report = session.rebase(state)
    assert report.outcomes == (ChoiceNarrowed("?t", ("cup1",), ("cup3",)),)
    assert session.is_complete
    assert session.goal().arguments[1].objects == ("cup1",)


def test_rebase_reports_impossible_choices_and_refines_afresh(
    session: GoalMenu, problem: Problem
) -> None:
    session.choose("grasp")
    session.choose("with water")
    state = State(
        f for f in problem.init if not (f.predicate == "position" and f.args[0] in ("cup1", "cup3"))
    )
    report = session.rebase(state)
    assert report.outcomes == (ChoiceImpossible("?t", ("cup1", "cup3")),)
    assert not report.ok
    assert session.arguments[1].candidates.names() == ("bottle1", "cup2", "rose")
    assert not session.is_complete


def test_rebase_drops_an_action_without_instances(session: GoalMenu, problem: Problem) -> None:
    session.choose("grasp")
    report = session.rebase(State(f for f in problem.init if f.predicate != "position"))
    assert report.outcomes == (ActionImpossible("grasp"),)
    assert session.depth == 0


def test_rebase_of_a_complete_goal_keeps_it_complete(session: GoalMenu, problem: Problem) -> None:
    session.choose("grasp")
    session.choose("with water")
    session.choose("on the table")
    state = problem.init.set_value("position", ("cup1",), "shelf")
    report = session.rebase(state)
    assert report.outcomes == (ChoiceKept("?t", ("cup1",)),)
    assert session.is_complete
    # Re-described in the new world, where cup1 and cup3 are both red cups with water on
    # the shelf: no attribute tells them apart, so the one that helped (the colour) is kept.
    argument = session.goal().arguments[1]
    assert argument.objects == ("cup1",)
    assert argument.formula == "cup(x) ∧ colored(x, red)"
    assert argument.words == "the red cup"
