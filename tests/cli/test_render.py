"""Text of facts, plans, execution events and deltas."""

from __future__ import annotations

import msgspec
import pytest

from schemas.execution import (
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    PlanStarted,
    Replanned,
    ReplanReason,
    StepFailed,
    StepStarted,
    StepSucceeded,
)
from schemas.goals import ActionGoal, ArgumentChoice, MenuEntry, MenuView, PddlGoal
from schemas.plans import PlanOutcome, PlanReply, PlanStep
from schemas.world import DeltaCause, Fact, WorldDelta
from services.cli.goal_args import action_goal
from services.cli.render import (
    delta_text,
    event_text,
    fact_text,
    goal_text,
    menu_text,
    plan_text,
)
from services.pddl import Domain

FUNCTIONS = frozenset({"position", "at"})
CUP_LEFT = Fact(predicate="position", args=("cup1", "shelf-left"))
STEP = PlanStep(action="grasp", args=("omnirob", "cup1", "shelf-left"))


def test_facts_in_pddl_syntax() -> None:
    assert fact_text(CUP_LEFT, FUNCTIONS) == "(= (position cup1) shelf-left)"
    assert fact_text(CUP_LEFT) == "(position cup1 shelf-left)"  # without the domain
    assert fact_text(Fact(predicate="arm-empty", args=("omnirob",)), FUNCTIONS) == (
        "(arm-empty omnirob)"
    )


def test_a_plan_is_its_outcome_then_numbered_steps() -> None:
    reply = PlanReply(outcome=PlanOutcome.SOLVED, revision=3, steps=(STEP, STEP), cost=2.0)
    assert plan_text(reply) == (
        "solved at revision 3: 2 steps, cost 2\n"
        "  1. (grasp omnirob cup1 shelf-left)\n"
        "  2. (grasp omnirob cup1 shelf-left)"
    )
    none = PlanReply(outcome=PlanOutcome.UNSOLVABLE, revision=0, reason="proved unreachable")
    assert plan_text(none) == "unsolvable at revision 0\n  proved unreachable"


@pytest.mark.parametrize(
    ("event", "text"),
    [
        (
            PlanStarted(plan_id="g@0", steps=(STEP,), revision=0),
            "plan g@0 at revision 0: (grasp omnirob cup1 shelf-left)",
        ),
        (
            StepStarted(plan_id="g@0", index=0, skill_id="g-1", step=STEP),
            "step 1 (grasp omnirob cup1 shelf-left) (skill g-1)",
        ),
        (StepSucceeded(plan_id="g@0", index=0, skill_id="g-1"), "step 1 done (skill g-1)"),
        (
            StepFailed(plan_id="g@0", index=1, skill_id="g-2", reason="slipped"),
            "step 2 failed (skill g-2): slipped",
        ),
        (
            Replanned(
                old_plan_id="g@0", reason=ReplanReason.PLAN_INVALID, detail="cup moved", revision=4
            ),
            "replanning g@0 at revision 4: plan_invalid: cup moved",
        ),
        (GoalReached(revision=5), "reached at revision 5"),
        (GoalReached(revision=5, by_world=True), "reached at revision 5 (the world made it true)"),
        (GoalFailed(outcome=PlanOutcome.UNSOLVABLE, reason="no way"), "failed: unsolvable: no way"),
        (GoalCancelled(), "cancelled"),
    ],
)
def test_one_line_per_event(event, text: str) -> None:
    assert event_text(ExecutionEvent(goal_id="g", event=event)) == f"g {text}"


def test_a_delta_lists_what_left_and_what_came() -> None:
    delta = WorldDelta(
        revision=2,
        removed=(CUP_LEFT,),
        added=(Fact(predicate="position", args=("cup1", "shelf-right")),),
        cause=DeltaCause.PERCEPTION,
    )
    assert delta_text(delta, FUNCTIONS) == (
        "kb r2 perception: -(= (position cup1) shelf-left) +(= (position cup1) shelf-right)"
    )
    expected = WorldDelta(revision=3, cause=DeltaCause.SKILL, expected=True)
    assert delta_text(expected) == "kb r3 skill, expected: no change"


def test_an_action_goal_reads_as_words_without_helper_predicates(
    domain: Domain, fetch_cup: dict[str, str]
) -> None:
    goal = action_goal(domain, fetch_cup, "drop", ["?f=shelf-right,dining-table"])
    assert "choice-drop-f" in goal.pddl  # what the planner gets
    assert goal_text(goal) == "drop: omnirob; cup1; dining-table or shelf-right"
    described = ActionGoal(
        action="drop",
        arguments=(
            ArgumentChoice(objects=("omnirob",), words="the robot"),
            ArgumentChoice(objects=("cup1", "cup2"), words="a cup with water"),
            ArgumentChoice(objects=tuple(f"t{i}" for i in range(9)), words="any table"),
        ),
        pddl="(exists (?t - cup ?f - table) (and (choice-drop-t ?t) (= (position ?t) ?f)))",
    )
    assert goal_text(described) == (
        "drop: the robot [omnirob]; a cup with water [cup1, cup2]; any table [9 objects]"
    )
    assert goal_text(PddlGoal(pddl="(arm-empty omnirob)")) == "(arm-empty omnirob)"


def test_menus_show_keys_counts_and_what_a_world_change_dropped() -> None:
    entries = (
        MenuEntry(label="the left shelf", formula="shelf-left", objects=("shelf-left",)),
        MenuEntry(label="other", formula="furniture(x)", objects=("a", "b"), kind="other"),
        MenuEntry(label="any", formula="", objects=("a", "b", "shelf-left"), kind="any"),
        MenuEntry(label="back", formula="", objects=(), kind="back"),
    )
    view = MenuView(
        session_id="s1",
        revision=3,
        title="put the cup on a furniture",
        entries=entries,
        dropped=("?t: the red cup [cup1]",),
    )
    assert menu_text(view) == (
        "[s1 @ revision 3] put the cup on a furniture\n"
        "  no longer possible: ?t: the red cup [cup1]\n"
        "\n"
        "    0  the left shelf  (1)   shelf-left\n"
        "    1  other  (2)   furniture(x)\n"
        "    a  any  (3)\n"
        "    b  back"
    )
    offline = msgspec.structs.replace(view, session_id="", dropped=())
    assert menu_text(offline).splitlines()[0] == "put the cup on a furniture"


def test_step_numbers_are_the_executors_across_replans() -> None:
    """After a replan the new plan's first step is the goal's step 3, not 1 again; an
    event from an executor without numbers (0) shows its place in the plan."""
    events = [
        StepStarted(plan_id="g@0", index=1, number=2, skill_id="g/2", step=STEP),
        StepFailed(plan_id="g@0", index=1, number=2, skill_id="g/2", reason="moved"),
        StepStarted(plan_id="g@2", index=0, number=3, skill_id="g/3", step=STEP),
        StepSucceeded(plan_id="g@2", index=0, number=3, skill_id="g/3"),
        StepSucceeded(plan_id="g@2", index=1, skill_id="g/4"),
    ]
    assert [event_text(ExecutionEvent(goal_id="g", event=e)) for e in events] == [
        "g step 2 (grasp omnirob cup1 shelf-left) (skill g/2)",
        "g step 2 failed (skill g/2): moved",
        "g step 3 (grasp omnirob cup1 shelf-left) (skill g/3)",
        "g step 3 done (skill g/3)",
        "g step 2 done (skill g/4)",
    ]


def test_back_and_any_show_their_reserved_keys_when_an_entry_is_labelled_b_or_a() -> None:
    from schemas.goals import EntryKind, MenuEntry, MenuView
    from services.cli.menu_prompt import means_back, sent_entry

    view = MenuView(
        session_id="s",
        revision=0,
        title="drop: ?",
        entries=(
            MenuEntry(label="b", formula="", objects=("b",), kind=EntryKind.REFINE),
            MenuEntry(label="other", formula="", objects=(), kind=EntryKind.OTHER, key=":other"),
            MenuEntry(label="back", formula="", objects=(), kind=EntryKind.BACK, key=":back"),
        ),
    )
    text = menu_text(view)
    assert ":back  back" in text, text
    assert not means_back(view, "b") and means_back(view, "back") and means_back(view, ":back")
    assert sent_entry(view, "1") == ":other" and sent_entry(view, "0") == "b"
