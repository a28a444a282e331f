"""The planner's logic: outcomes, expected effects per step, the cache (real Fast Downward)."""

from __future__ import annotations

import pytest

from schemas.goals import ActionGoal, ArgumentChoice, Goal, PddlGoal
from schemas.plans import PlanOutcome
from schemas.world import Fact
from services.planner.planning import Planner, PlannerConfig
from tests.executor.loop import FETCH

pytestmark = pytest.mark.integration

CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")


def test_a_plan_carries_the_effects_each_step_is_expected_to_have() -> None:
    planned, cached = Planner(FETCH).plan(FETCH.init, CUP_ON_TABLE)
    assert planned.outcome is PlanOutcome.SOLVED and not cached
    assert [s.action for s in planned.steps] == ["approach", "grasp", "move", "approach", "drop"]
    grasp = planned.steps[1]
    assert grasp.adds == (Fact(predicate="position", args=("cup1", "omnirob")),)
    assert set(grasp.deletes) == {
        Fact(predicate="arm-empty", args=("omnirob",)),
        Fact(predicate="position", args=("cup1", "shelf-left")),
    }
    assert planned.cost == 5


def test_identical_requests_are_answered_from_the_cache() -> None:
    planner = Planner(FETCH)
    first, _ = planner.plan(FETCH.init, CUP_ON_TABLE)
    again, cached = planner.plan(FETCH.init, CUP_ON_TABLE)
    assert cached and again == first and planner.planner_calls == 1
    moved = FETCH.init.set_value("position", ("cup1",), "shelf-right")
    other, cached = planner.plan(moved, CUP_ON_TABLE)
    assert not cached and planner.planner_calls == 2
    assert other.steps[0].args == ("omnirob", "shelf-right", "pantry")


def test_the_cache_is_bounded() -> None:
    planner = Planner(FETCH, PlannerConfig(cache_size=1))
    planner.plan(FETCH.init, CUP_ON_TABLE)
    planner.plan(FETCH.init, PddlGoal(pddl="(= (position cup1) shelf-right)"))
    planner.plan(FETCH.init, CUP_ON_TABLE)
    assert planner.planner_calls == 3


@pytest.mark.parametrize(
    ("goal", "outcome", "reason"),
    [
        (PddlGoal(pddl="(= (position cup1) shelf-left)"), PlanOutcome.GOAL_HOLDS, "holds already"),
        (
            PddlGoal(pddl="(and (arm-empty omnirob) (= (position cup1) omnirob))"),
            PlanOutcome.UNSOLVABLE,
            "unreachable",
        ),
        (
            PddlGoal(pddl="(= (position cup1) dining-tabel)"),
            PlanOutcome.INVALID_GOAL,
            "unknown object 'dining-tabel'",
        ),
        (PddlGoal(pddl="(= (position cup1)"), PlanOutcome.INVALID_GOAL, "never closed"),
        (PddlGoal(pddl=""), PlanOutcome.INVALID_GOAL, "empty goal"),
        (
            ActionGoal(action="fly", arguments=(ArgumentChoice(objects=("omnirob",)),)),
            PlanOutcome.INVALID_GOAL,
            "unknown action 'fly'",
        ),
    ],
)
def test_typed_outcomes_say_why(goal: Goal, outcome: PlanOutcome, reason: str) -> None:
    planned, _ = Planner(FETCH).plan(FETCH.init, goal)
    assert planned.outcome is outcome and reason in planned.reason and not planned.steps


def test_an_action_goal_leaves_the_binding_to_the_planner() -> None:
    either_shelf = ActionGoal(
        action="drop",
        arguments=(
            ArgumentChoice(objects=("omnirob",)),
            ArgumentChoice(objects=("cup1",)),
            ArgumentChoice(objects=("shelf-right", "dining-table")),
        ),
    )
    planned, _ = Planner(FETCH).plan(FETCH.init, either_shelf)
    # The right shelf is in the same room: cheaper than carrying the cup to the kitchen.
    assert planned.steps[-1].args == ("omnirob", "cup1", "shelf-right")
    assert len(planned.steps) == 4
