"""Robot faults in the skill contract, decided by the executor's state machine: skill
deadlines in sim time, a robot that restarted mid-skill, a robot that stays away, and
step numbers and skill ids that go on across replans and executor restarts."""

from __future__ import annotations

import pytest

from schemas.disturb import Disturbance, MoveObject, OnSkill
from schemas.execution import (
    GoalFailed,
    GoalReached,
    Replanned,
    ReplanReason,
    StepFailed,
    StepFailure,
    StepStarted,
    StepSucceeded,
)
from schemas.goals import PddlGoal
from schemas.plans import PlanOutcome
from services.executor.deadlines import BudgetError, SkillBudgets
from services.executor.execution import CallSkill, CancelSkill
from tests.executor.loop import Loop

CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")
MOVE_CUP_ON_GRASP = Disturbance(
    disturbance_id="d",
    change=MoveObject(object="cup1", to="shelf-right"),
    when=OnSkill(action="grasp"),
)


def started(loop: Loop) -> list[StepStarted]:
    return [e for e in loop.events if isinstance(e, StepStarted)]


def test_a_skill_that_never_ends_is_cancelled_at_its_sim_time_deadline_and_replanned() -> None:
    # The first grasp hangs (the robot would take 10,000 steps); its budget is 2 s of sim
    # time, i.e. 40 steps of 50 ms.
    loop = Loop(
        CUP_ON_TABLE,
        durations={"*": 3, "grasp": 10_000},
        budgets=SkillBudgets.parse(["grasp=2"]),
    )
    loop._do(loop.execution.start())
    while not any(isinstance(e, StepFailed) for e in loop.events):
        assert loop.robot.step < 200, "the deadline never fired"
        loop.tick()
    (failed,) = [e for e in loop.events if isinstance(e, StepFailed)]
    grasp = started(loop)[1]
    assert failed.failure is StepFailure.DEADLINE
    assert failed.skill_id == grasp.skill_id == loop.cancels[0]
    assert failed.reason == (
        "(grasp omnirob cup1 shelf-left) did not end by its deadline (2 s of sim time)"
    )
    assert grasp.deadline_ns > 0
    # 3 steps of approach, then the grasp's 40 steps: it fails on the first step past them.
    assert loop.robot.step == 3 + 40 + 1
    replan = loop.events[loop.events.index(failed) + 1]
    assert isinstance(replan, Replanned) and replan.reason is ReplanReason.STEP_FAILED
    # The hanging skill was stopped on the robot; the replanned grasp runs now.
    assert loop.robot.running is not None
    assert loop.robot.running.call.skill_id == started(loop)[2].skill_id != grasp.skill_id


def test_a_goal_whose_skills_always_hang_ends_failed_within_the_replan_bound() -> None:
    loop = Loop(
        CUP_ON_TABLE,
        durations={"*": 10_000},
        budgets=SkillBudgets.parse(["*=1"]),
    )
    # One replan: the bound ends the goal before the second failure of the same step
    # on the same kb revision does (that ends it too: test_execution).
    loop.execution.max_replans = 1
    events = loop.run(max_steps=1_000)
    assert isinstance(events[-1], GoalFailed), loop.kinds()
    assert "gave up after 1 replans" in events[-1].reason
    assert sum(isinstance(e, StepFailed) for e in events) == 2


def test_a_robot_restarted_during_the_grasp_fails_the_step_and_the_goal_is_still_reached() -> None:
    loop = Loop(CUP_ON_TABLE, durations={"*": 3, "grasp": 10})
    loop._do(loop.execution.start())
    while len(started(loop)) < 2:
        loop.tick()
    loop.tick()
    loop.restart_robot()
    failed = next(e for e in loop.events if isinstance(e, StepFailed))
    assert failed.failure is StepFailure.ROBOT_RESTARTED
    assert failed.reason == "robot restarted during (grasp omnirob cup1 shelf-left)"
    replan = loop.events[loop.events.index(failed) + 1]
    assert isinstance(replan, Replanned) and replan.reason is ReplanReason.STEP_FAILED
    for _ in range(200):
        if isinstance(loop.events[-1], GoalReached):
            break
        loop.tick()
    assert isinstance(loop.events[-1], GoalReached), loop.kinds()


def test_nothing_is_dispatched_while_the_robot_is_away_and_a_lost_robot_ends_the_goal() -> None:
    loop = Loop(CUP_ON_TABLE)
    loop.execution.on_robot(False)
    commands = loop.execution.start()
    loop._do(commands)  # the plan comes, but the robot is away
    assert loop.calls == [] and not started(loop)
    end = loop.execution.on_robot_lost("the robot (skills) has been gone for 30 s")
    assert [type(c).__name__ for c in end] == ["Emit"]
    loop._do(end)
    assert isinstance(loop.events[-1], GoalFailed)
    assert loop.events[-1].outcome is PlanOutcome.ERROR
    assert loop.events[-1].reason == "the robot (skills) has been gone for 30 s"


def test_a_robot_that_comes_back_before_anything_ran_just_gets_the_next_step() -> None:
    loop = Loop(CUP_ON_TABLE)
    loop.execution.on_robot(False)
    loop._do(loop.execution.start())
    assert loop.calls == []
    commands = loop.execution.on_robot(True)
    assert [type(c) for c in commands[1:]] == [CallSkill]
    assert not any(isinstance(c, CancelSkill) for c in commands)


def test_step_numbers_go_on_across_replans_while_plan_indices_restart() -> None:
    loop = Loop(CUP_ON_TABLE, disturbances=(MOVE_CUP_ON_GRASP,))
    events = loop.run()
    assert isinstance(events[-1], GoalReached)
    numbers = [e.number for e in started(loop)]
    assert numbers == list(range(1, 8))
    assert [e.index for e in started(loop)] == [0, 1, 0, 1, 2, 3, 4]
    ended = [e for e in events if isinstance(e, StepSucceeded | StepFailed)]
    assert [e.number for e in ended] == numbers
    assert len({e.skill_id for e in started(loop)}) == 7


def test_a_resumed_execution_goes_on_with_its_predecessors_count_under_a_new_prefix() -> None:
    loop = Loop(CUP_ON_TABLE, skill_prefix="g~1", skill_count=2)
    loop.run()
    assert [c.skill_id for c in loop.calls] == [f"g~1/{n}" for n in range(3, 8)]
    assert [e.number for e in started(loop)] == [3, 4, 5, 6, 7]


@pytest.mark.parametrize("entry", ["grasp", "grasp=", "=3", "grasp=-1", "grasp=nan", "*=inf"])
def test_bad_budgets_are_refused_naming_the_entry(entry: str) -> None:
    with pytest.raises(BudgetError, match="ACTION=SECONDS") as caught:
        SkillBudgets.parse([entry])
    assert repr(entry) in str(caught.value)
