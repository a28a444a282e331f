"""The executor's decisions on the paper's fetch-and-carry task, in-process."""

from __future__ import annotations

from schemas.disturb import AtStep, Disturbance, MoveObject, OnSkill
from schemas.execution import GoalFailed, GoalReached, Replanned, ReplanReason
from schemas.goals import ActionGoal, ArgumentChoice, PddlGoal
from schemas.plans import PlanOutcome
from services.executor.execution import CancelSkill, Emit, Phase, RequestPlan
from services.pddl import Fact
from tests.executor.loop import Loop

CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")
ORIGINAL_PLAN = 5  # approach shelf, grasp, move to the kitchen, approach table, drop


def move_cup(to: str, when: AtStep | OnSkill) -> Disturbance:
    return Disturbance(disturbance_id="d", change=MoveObject(object="cup1", to=to), when=when)


def test_undisturbed_run_executes_the_plan_and_reaches_the_goal() -> None:
    loop = Loop(CUP_ON_TABLE)
    events = loop.run()
    assert len(loop.calls) == ORIGINAL_PLAN
    assert loop.kinds() == ["PlanStarted"] + ["StepStarted", "StepSucceeded"] * 5 + ["GoalReached"]
    assert isinstance(events[-1], GoalReached) and not events[-1].by_world
    assert loop.kb.state.value("position", ("cup1",)) == "dining-table"


def test_cup_moved_as_the_robot_is_about_to_grasp_costs_exactly_two_extra_actions() -> None:
    loop = Loop(CUP_ON_TABLE, disturbances=(move_cup("shelf-right", OnSkill(action="grasp")),))
    events = loop.run()
    assert isinstance(events[-1], GoalReached)
    assert len(loop.calls) == ORIGINAL_PLAN + 2
    (replan,) = [e for e in events if isinstance(e, Replanned)]
    assert replan.reason is ReplanReason.STEP_FAILED
    assert [(c.action, c.args[-1]) for c in loop.calls[2:4]] == [
        ("approach", "pantry"),
        ("grasp", "shelf-right"),
    ]
    assert loop.calls[2].args[1] == "shelf-right"


def test_cup_moved_during_the_approach_replans_once_the_approach_ends() -> None:
    loop = Loop(CUP_ON_TABLE, disturbances=(move_cup("shelf-right", AtStep(step=1)),))
    events = loop.run()
    (replan,) = [e for e in events if isinstance(e, Replanned)]
    assert replan.reason is ReplanReason.PLAN_INVALID
    assert "no longer applicable" in replan.detail
    # The approach to the left shelf ran to its end; then one more approach than planned.
    assert len(loop.calls) == ORIGINAL_PLAN + 1
    assert isinstance(events[-1], GoalReached)


def test_a_change_the_plan_survives_causes_no_replan() -> None:
    loop = Loop(CUP_ON_TABLE)
    loop._do(loop.execution.start())  # planned; the first skill runs
    change = loop.kb.apply([Fact("in", ("me", "pantry"))])  # the person walks about
    assert change is not None
    assert loop.execution.on_world(loop.kb.state, loop.kb.revision, expected=False) == []
    assert loop.execution.pending_replan is None


def test_a_disturbance_that_makes_the_goal_true_ends_the_run_at_once() -> None:
    loop = Loop(CUP_ON_TABLE, disturbances=(move_cup("dining-table", AtStep(step=2)),))
    events = loop.run()
    assert isinstance(events[-1], GoalReached) and events[-1].by_world
    assert len(loop.calls) == 1, "only the first step had been dispatched"
    assert loop.cancels == [loop.calls[0].skill_id], "... and it is stopped: nothing left to do"


def test_a_change_undone_before_the_running_step_ends_calls_the_replan_off() -> None:
    """The cup leaves the shelf the robot drives to (the grasp would fail: replan pending),
    then is put back before the approach ends: the plan goes on as it was."""
    loop = Loop(CUP_ON_TABLE)
    loop._do(loop.execution.start())
    for shelf in ("shelf-right", "shelf-left"):
        loop.kb.apply([Fact("position", ("cup1", shelf))])
        assert loop.execution.on_world(loop.kb.state, loop.kb.revision, expected=False) == []
        if shelf == "shelf-right":
            assert loop.execution.pending_replan is not None
    assert loop.execution.pending_replan is None
    while loop.execution.phase is not Phase.DONE:
        loop.tick()
    events = loop.events
    assert not [e for e in events if isinstance(e, Replanned)]
    assert len(loop.calls) == ORIGINAL_PLAN and isinstance(events[-1], GoalReached)


def test_an_impossible_goal_fails_fast_with_the_planners_reason() -> None:
    loop = Loop(PddlGoal(pddl="(and (arm-empty omnirob) (= (position cup1) omnirob))"))
    events = loop.run()
    assert loop.calls == []
    assert isinstance(events[-1], GoalFailed)
    assert events[-1].outcome is PlanOutcome.UNSOLVABLE
    assert "unreachable" in events[-1].reason


def test_a_goal_that_holds_already_needs_no_plan() -> None:
    loop = Loop(PddlGoal(pddl="(= (position cup1) shelf-left)"))
    events = loop.run()
    assert loop.kinds() == ["GoalReached"] and events[0].by_world


def test_an_action_goal_lets_the_planner_pick_the_binding() -> None:
    goal = ActionGoal(
        action="drop",
        arguments=(
            ArgumentChoice(objects=("omnirob",)),
            ArgumentChoice(objects=("cup1",)),
            ArgumentChoice(objects=("dining-table",)),
        ),
    )
    loop = Loop(goal)
    assert isinstance(loop.run()[-1], GoalReached)
    assert loop.calls[-1].action == "drop"


def test_an_injected_skill_failure_is_replanned() -> None:
    loop = Loop(CUP_ON_TABLE, failures={"move": {1}})
    events = loop.run()
    assert isinstance(events[-1], GoalReached)
    assert [e.reason for e in events if isinstance(e, Replanned)] == [ReplanReason.STEP_FAILED]
    assert len(loop.calls) == ORIGINAL_PLAN + 1


def test_cancel_ends_the_execution_and_stops_the_running_skill() -> None:
    loop = Loop(CUP_ON_TABLE)
    loop._do(loop.execution.start())
    assert loop.robot.running is not None, "the approach runs"
    loop._do(loop.execution.cancel())
    assert loop.kinds()[-1] == "GoalCancelled"
    assert loop.robot.running is None, "the robot was told to stop"
    assert loop.kb.revision == 0, "a cancelled skill has no effects"
    assert loop.execution.cancel() == []


def _grasp_running() -> tuple[Loop, str]:
    loop = Loop(CUP_ON_TABLE)
    loop._do(loop.execution.start())
    while not (loop.execution.index == 1 and loop.execution.skill_id):
        loop.tick()
    loop.kb.apply([Fact("position", ("cup1", "shelf-right"))])
    loop.robot.world_changed(loop.kb.state)
    return loop, loop.execution.skill_id


def test_a_change_the_camera_saw_that_dooms_the_running_grasp_stops_it_and_replans() -> None:
    """The camera sees the cup leave the shelf while the robot reaches for it: the grasp
    cannot succeed, and the robot does not know; the grasp is stopped and the same goal
    replanned on that delta, not once the grasp has failed by itself."""
    loop, grasp = _grasp_running()
    state, revision = loop.kb.state, loop.kb.revision
    commands = loop.execution.on_world(state, revision, expected=False, perceived=True)
    assert commands[0] == CancelSkill(grasp)
    (replan,) = [c.event for c in commands if isinstance(c, Emit)]
    assert isinstance(replan, Replanned) and replan.reason is ReplanReason.PLAN_INVALID
    assert replan.detail == (
        "(grasp omnirob cup1 shelf-left) stopped: its precondition no longer holds at revision 2"
    )
    assert isinstance(commands[-1], RequestPlan)
    loop._do(commands)
    while loop.execution.phase is not Phase.DONE:
        loop.tick()
    assert loop.cancels == [grasp] and isinstance(loop.events[-1], GoalReached)
    assert [(c.action, c.args[-1]) for c in loop.calls[2:4]] == [
        ("approach", "pantry"),
        ("grasp", "shelf-right"),
    ]


def test_a_change_the_robot_reported_leaves_its_running_skill_to_fail_by_itself() -> None:
    loop, _ = _grasp_running()
    state, revision = loop.kb.state, loop.kb.revision
    assert loop.execution.on_world(state, revision, expected=False) == []


def test_a_step_failing_twice_on_an_unchanged_world_is_not_run_a_third_time() -> None:
    """The drive to the kitchen fails whenever it is called and changes nothing: it is
    retried once, then the goal fails with its reason (not ten replans of the same call)."""
    loop = Loop(CUP_ON_TABLE, failures={"move": set(range(1, 20))})
    events = loop.run()
    assert [c.action for c in loop.calls].count("move") == 2
    last = events[-1]
    assert isinstance(last, GoalFailed) and last.outcome is PlanOutcome.ERROR
    assert last.reason.startswith("(move omnirob kitchen pantry) failed 2 times on the unchanged")
    assert "last: " in last.reason and "gave up" not in last.reason
    assert loop.execution.replans == 2
