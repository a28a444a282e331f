"""The executor decides the same whichever order a step's two endings reach it in: the
kb's delta with the skill's effects (stamped when the robot sent them) and the robot's
SUCCEEDED event (published once the kb took them, stamped later: its clock ran on). The
next step's deadline counts from their stamps, so a replay that feeds them in the
recorder's order asks the robot for the same call the run asked for."""

from __future__ import annotations

import threading

from schemas.execution import EXECUTOR_GOAL, SubmitGoal
from schemas.plans import PlanReply, PlanStep
from schemas.skills import (
    SIM_SKILL,
    SIM_SKILL_EVENTS,
    SkillAccepted,
    SkillCall,
    SkillEvent,
    SkillStatus,
)
from schemas.world import KB_UPDATE, DeltaCause, StateUpdate, WorldDelta
from services.executor.deadlines import DEFAULT_BUDGET_S, NS_PER_S
from services.executor.execution import CallSkill, Command, Emit, Execution
from services.executor.service import ExecutorService
from services.kb.knowledge import KnowledgeBase
from services.kb.service import KbService
from services.pddl import Problem
from services.planner.planning import Planner
from services.planner.service import PlannerService
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.world.facts import from_wire
from services.world.resolve import resolve_goal
from tests.executor.loop import FETCH
from tests.executor.test_execution import CUP_ON_TABLE
from tests.support.waiting import wait_for

EFFECTS_SENT_NS = 3_000_000_000  # the step the approach ended at
ACKNOWLEDGED_NS = 3_200_000_000  # the step the kb's answer reached the robot at


def _approach_ends(order: str) -> list[Command]:
    """The fetch plan's approach ends; the executor takes its effects (D) and its end (E)
    in `order`, each as its service adapter hands them over (the stamp moves its sim time
    first). The commands that follow."""
    kb = KnowledgeBase(FETCH.domain, FETCH)
    execution = Execution(
        goal_id="g",
        goal=resolve_goal(CUP_ON_TABLE, FETCH),
        problem=FETCH,
        state=kb.state,
        revision=0,
        now_ns=0,
    )
    execution.start()
    planned, _ = Planner(FETCH).plan(kb.state, CUP_ON_TABLE)
    reply = PlanReply(outcome=planned.outcome, revision=0, steps=planned.steps, plan_id="p0")
    (approach,) = [c for c in execution.on_plan(reply) if isinstance(c, CallSkill)]
    step = approach.step
    kb.skill_started(approach.skill_id, step.action, tuple(step.args))
    change = kb.apply(from_wire(step.adds), from_wire(step.deletes))
    assert change is not None and change.expected
    delta = WorldDelta(
        stamp_ns=EFFECTS_SENT_NS,
        revision=kb.revision,
        cause=DeltaCause.SKILL,
        expected=True,
        skill_id=approach.skill_id,
    )
    ended = SkillEvent(
        stamp_ns=ACKNOWLEDGED_NS,
        skill_id=approach.skill_id,
        status=SkillStatus.SUCCEEDED,
        step=64,
        action=step.action,
        args=step.args,
    )
    commands: list[Command] = []
    for which in order:
        if which == "D":
            commands += execution.on_clock(delta.stamp_ns)
            commands += execution.on_delta(kb.state, kb.revision, delta)
        else:
            commands += execution.on_clock(ended.stamp_ns)
            commands += execution.on_skill_event(ended)
    return commands


def test_the_next_steps_deadline_counts_from_the_later_stamp_in_either_order() -> None:
    effects_first = _approach_ends("DE")
    end_first = _approach_ends("ED")
    assert effects_first == end_first
    (grasp,) = [c for c in end_first if isinstance(c, CallSkill)]
    assert grasp.step.action == "grasp"
    assert grasp.deadline_ns == ACKNOWLEDGED_NS + round(DEFAULT_BUDGET_S * NS_PER_S)
    started = [c.event for c in end_first if isinstance(c, Emit)]
    assert [type(e).__name__ for e in started] == ["StepSucceeded", "StepStarted"]


def _adapter_takes_the_approachs_end(order: str) -> SkillCall:
    """The executor service on an in-memory bus with the kb and the planner, the test
    standing in for the robot; the approach's effects (D, the kb's delta of the robot's
    update) and its end (E) reach the executor in `order`, as a loaded transport may hand
    them over. The robot's call for the step after the approach."""
    network = MemoryNetwork()
    kb_bus, planner_bus, executor_bus, robot = (
        MemoryBus(network, service=name) for name in ("kb", "planner", "executor", "skills")
    )
    calls: list[SkillCall] = []

    def on_call(call: SkillCall, _key: str) -> SkillAccepted:
        calls.append(call)
        started = SkillEvent(
            stamp_ns=0, skill_id=call.skill_id, status=SkillStatus.STARTED, step=0,
            action=call.action, args=call.args,
        )  # fmt: skip
        robot.publish(SIM_SKILL_EVENTS, started)
        return SkillAccepted(skill_id=call.skill_id, step=0)

    try:
        KbService(kb_bus, KnowledgeBase(FETCH.domain, FETCH)).start()
        PlannerService(planner_bus, Planner(FETCH)).start()
        robot.serve(SIM_SKILL, on_call)
        executor = ExecutorService(executor_bus, FETCH)
        executor.start()
        robot.request(EXECUTOR_GOAL, SubmitGoal(goal_id="g", goal=CUP_ON_TABLE), timeout_s=10)
        (approach,) = wait_for(lambda: calls, 60, "the approach called")
        network.settle()
        ended = SkillEvent(
            stamp_ns=ACKNOWLEDGED_NS, skill_id=approach.skill_id, status=SkillStatus.SUCCEEDED,
            step=64, action=approach.action, args=approach.args,
        )  # fmt: skip
        effects = StateUpdate(
            stamp_ns=EFFECTS_SENT_NS,
            add=approach_step(FETCH).adds,
            remove=approach_step(FETCH).deletes,
            cause=DeltaCause.SKILL,
            skill_id=approach.skill_id,
        )
        queued = threading.Event()  # the executor takes both only once both are queued
        executor_bus.dispatcher.submit(queued.wait)
        for which in order:
            if which == "D":
                robot.request(KB_UPDATE, effects, timeout_s=10)
            else:
                executor_bus.dispatcher.submit(lambda: executor.on_skill_event(ended, ""))
        queued.set()
        (_, after) = wait_for(lambda: calls[1:] and calls, 30, "the next step called")
        return after
    finally:
        for bus in (robot, executor_bus, planner_bus, kb_bus):
            bus.close()


def approach_step(problem: Problem) -> PlanStep:
    planned, _ = Planner(problem).plan(problem.init, CUP_ON_TABLE)
    return planned.steps[0]


def test_the_executor_service_calls_the_next_step_with_one_deadline_in_either_order() -> None:
    effects_first = _adapter_takes_the_approachs_end("DE")
    end_first = _adapter_takes_the_approachs_end("ED")
    assert effects_first.action == end_first.action == "grasp"
    assert effects_first.deadline_ns == end_first.deadline_ns
    assert end_first.deadline_ns == ACKNOWLEDGED_NS + round(DEFAULT_BUDGET_S * NS_PER_S)
