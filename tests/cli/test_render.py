"""Text of facts, plans, execution events and deltas."""

from __future__ import annotations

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
from schemas.plans import PlanOutcome, PlanReply, PlanStep
from schemas.world import DeltaCause, Fact, WorldDelta
from services.cli.render import delta_text, event_text, fact_text, plan_text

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
