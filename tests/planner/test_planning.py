"""The planner's logic: outcomes, expected effects per step, the cache (real Fast Downward)."""

from __future__ import annotations

import math

import pytest

from schemas.goals import ActionGoal, ArgumentChoice, Goal, PddlGoal
from schemas.plans import PlanOutcome
from schemas.world import Fact
from services.pddl.fast_downward import LimitError
from services.planner.planning import (
    InvalidLimit,
    Planner,
    PlannerConfig,
    requested_time_limit,
)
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


@pytest.mark.parametrize("requested_s", [1e300, -1.0, math.nan, math.inf, 301.0])
def test_requested_time_limits_are_bounded(requested_s: float) -> None:
    planner = Planner(FETCH)
    with pytest.raises(InvalidLimit) as refused:
        planner.plan(FETCH.init, CUP_ON_TABLE, requested_s)
    assert f"time_limit_s={requested_s!r} is out of range" in str(refused.value)
    assert "give 0 (the planner's default, 30 s) or seconds in (0, 300]" in str(refused.value)
    assert planner.planner_calls == 0


def test_zero_asks_for_the_default_and_a_limit_in_range_is_kept() -> None:
    config = PlannerConfig(time_limit_s=20.0, max_time_limit_s=60.0)
    assert requested_time_limit(0.0, config) == 20.0
    assert requested_time_limit(0.5, config) == 0.5
    assert requested_time_limit(60.0, config) == 60.0


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"time_limit_s": 100.0, "max_time_limit_s": 50.0}, "above the most a request"),
        ({"max_time_limit_s": math.nan}, "time limit nan s is out of range"),
        ({"memory_limit_mb": 10}, "memory limit 10 MiB is out of range"),
    ],
)
def test_the_planner_config_is_checked(fields: dict[str, float], message: str) -> None:
    with pytest.raises(LimitError, match=message):
        PlannerConfig(**fields)  # type: ignore[arg-type]


def test_only_outcomes_decided_by_the_request_are_cached() -> None:
    planner = Planner(FETCH)
    planner.stop()  # every Fast Downward run now ends in ERROR
    first, _ = planner.plan(FETCH.init, CUP_ON_TABLE)
    again, cached = planner.plan(FETCH.init, CUP_ON_TABLE)
    assert first.outcome is again.outcome is PlanOutcome.ERROR and "stopped" in first.reason
    assert not cached and planner.planner_calls == 2


def test_an_incomplete_search_is_not_reported_unsolvable() -> None:
    """Hill climbing gives up on a goal it cannot reach: the planner says so."""
    planner = Planner(FETCH, PlannerConfig(search=("--search", "ehc(goalcount())")))
    unreachable = PddlGoal(pddl="(and (arm-empty omnirob) (= (position cup1) omnirob))")
    planned, _ = planner.plan(FETCH.init, unreachable)
    assert planned.outcome is PlanOutcome.SEARCH_INCOMPLETE
    assert "not proved unsolvable" in planned.reason


def test_a_plan_reports_the_cost_fast_downward_minimised() -> None:
    """With action costs and a total-cost metric the cheapest plan is the longer one."""
    from tests.pddl.features import load

    roads = load("roads")
    planned, _ = Planner(roads).plan(roads.init, PddlGoal(pddl="(lies p1 d)"))
    assert planned.outcome is PlanOutcome.SOLVED, planned.reason
    assert planned.cost == 7 and len(planned.steps) == 5
