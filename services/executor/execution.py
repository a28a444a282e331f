"""Executing one goal: plan, dispatch, monitor, replan — as a pure state machine.

`Execution` takes inputs (a plan reply, a new world state, a skill event) and returns
commands (`RequestPlan`, `CallSkill`, `Emit`) for the service adapter to carry out, so
every decision is a function of the messages received, in order, and can be replayed.

Rules:
- A step is dispatched only if its precondition holds in the latest world state.
- A step is done when its skill succeeded *and* the state shows its expected effects
  (the kb applies them); then the next step follows.
- A change that the running skill was expected to make is not a disturbance. Any other
  change makes the execution check whether the rest of the plan (the running step
  included) still reaches the goal from the new state; only if it does not is the same
  goal replanned — at once when no skill runs, else as soon as the running one ends.
- A failed step is replanned from the state it left.
- The execution ends as soon as the goal holds, also when the world made it true, and
  fails with the planner's reason when no plan exists; after `max_replans` replans it
  gives up.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from schemas.execution import (
    ExecutionChange,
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
from schemas.skills import SkillEvent, SkillStatus
from services.pddl import PddlError, Problem, State
from services.pddl.semantics import effects, is_applicable
from services.world.facts import from_wire
from services.world.resolve import ResolvedGoal

DEFAULT_MAX_REPLANS = 10


@dataclass(frozen=True)
class RequestPlan:
    revision: int


@dataclass(frozen=True)
class CallSkill:
    skill_id: str
    step: PlanStep


@dataclass(frozen=True)
class CancelSkill:
    skill_id: str


@dataclass(frozen=True)
class Emit:
    event: ExecutionChange


Command = RequestPlan | CallSkill | CancelSkill | Emit


class Phase(enum.Enum):
    PLANNING = "planning"  # waiting for a plan reply
    STEPPING = "stepping"  # a plan is in hand; a skill may be running
    DONE = "done"


def plan_reaches_goal(
    steps: tuple[PlanStep, ...],
    state: State,
    problem: Problem,
    goal: ResolvedGoal,
    *,
    first_is_running: bool = False,
) -> str | None:
    """None if `steps` run from `state` reach `goal`; else why not. A running first step
    is assumed to complete (its precondition was checked when it was dispatched)."""
    for index, step in enumerate(steps):
        action = problem.domain.actions[step.action]
        try:
            running = first_is_running and index == 0
            if not running and not is_applicable(action, step.args, state, problem):
                return f"step {index + 1} ({step.action} {' '.join(step.args)}) is no longer applicable"
            adds, deletes = effects(action, step.args, state, problem)
        except PddlError as error:
            return f"step {index + 1}: {error}"
        state = state.apply(adds, deletes)
    if not goal.holds_in(state, problem):
        return "the plan no longer ends in the goal"
    return None


@dataclass
class Execution:
    goal_id: str
    goal: ResolvedGoal
    problem: Problem
    state: State
    revision: int
    max_replans: int = DEFAULT_MAX_REPLANS
    skill_prefix: str = ""  # skill ids are <prefix>/<n>; default: the goal id
    phase: Phase = Phase.PLANNING
    plan: PlanReply | None = None
    index: int = 0  # the step being executed or next
    skill_id: str = ""  # the running skill, "" if none
    skill_succeeded: bool = False  # ... and is only waiting for its effects to show
    skill_count: int = 0
    replans: int = 0
    pending_replan: tuple[ReplanReason, str] | None = None
    robot_busy: bool = False  # a dispatch was refused because another skill runs

    # -- inputs --------------------------------------------------------------------------
    def start(self) -> list[Command]:
        if self.goal.holds_in(self.state, self.problem):
            return self._finish(GoalReached(revision=self.revision, by_world=True))
        return [RequestPlan(self.revision)]

    def on_plan(self, reply: PlanReply) -> list[Command]:
        if self.phase is not Phase.PLANNING:
            return []
        if reply.outcome is PlanOutcome.GOAL_HOLDS:
            return self._finish(GoalReached(revision=self.revision, by_world=True))
        if reply.outcome is not PlanOutcome.SOLVED:
            return self._finish(GoalFailed(outcome=reply.outcome, reason=reply.reason))
        if reply.revision != self.revision:
            why = plan_reaches_goal(reply.steps, self.state, self.problem, self.goal)
            if why is not None:  # the world moved on while the planner worked
                return self._replan(ReplanReason.PLAN_INVALID, why)
        self.plan, self.index, self.phase = reply, 0, Phase.STEPPING
        commands: list[Command] = [
            Emit(PlanStarted(plan_id=reply.plan_id, steps=reply.steps, revision=reply.revision))
        ]
        return commands + self._advance()

    def on_plan_error(self, outcome: PlanOutcome, reason: str) -> list[Command]:
        if self.phase is not Phase.PLANNING:
            return []
        return self._finish(GoalFailed(outcome=outcome, reason=reason))

    def on_world(self, state: State, revision: int, expected: bool) -> list[Command]:
        """A new kb revision; `expected`: every change was an effect of this execution's
        running skill (the caller checks the delta's skill id)."""
        self.state, self.revision = state, revision
        if self.phase is Phase.DONE:
            return []
        if self.goal.holds_in(state, self.problem):
            if expected and self.skill_id and self._effects_visible():
                # The running step's own effects reached the goal: that step is done.
                done = StepSucceeded(
                    plan_id=self.plan.plan_id,
                    index=self.index,  # type: ignore[union-attr]
                    skill_id=self.skill_id,
                )
                return [Emit(done), *self._finish(GoalReached(revision=revision))]
            by_world = not expected or self.plan is None
            return self._finish(GoalReached(revision=revision, by_world=by_world))
        if self.phase is Phase.PLANNING:
            return []  # the reply is checked against the latest state when it comes
        if self.skill_succeeded and self._effects_visible():
            return self._step_done()
        if expected:
            return []
        return self._check_rest()

    def on_skill_event(self, event: SkillEvent) -> list[Command]:
        if self.phase is Phase.DONE:
            return []
        if event.skill_id != self.skill_id:
            if self.robot_busy and event.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED):
                self.robot_busy = False  # the robot is free again: dispatch what was refused
                return self._advance()
            return []
        match event.status:
            case SkillStatus.SUCCEEDED:
                self.skill_succeeded = True
                return self._step_done() if self._effects_visible() else []
            case SkillStatus.FAILED:
                return self._step_failed(event.reason or "the skill failed")
        return []

    def on_skill_rejected(self, skill_id: str, reason: str, busy: bool) -> list[Command]:
        """The robot refused the call: busy (wait for it) or unable (replan)."""
        if skill_id != self.skill_id or self.phase is Phase.DONE:
            return []
        self.skill_id = ""
        if busy:
            self.robot_busy = True
            return []
        return self._step_failed(reason, skill_id)

    def cancel(self) -> list[Command]:
        """End the execution; a skill still running is stopped."""
        if self.phase is Phase.DONE:
            return []
        running = self.skill_id if self.skill_id and not self.skill_succeeded else ""
        stop: list[Command] = [CancelSkill(running)] if running else []
        return stop + self._finish(GoalCancelled())

    # -- decisions -----------------------------------------------------------------------
    def _advance(self) -> list[Command]:
        """Dispatch the next step, if nothing runs and its precondition holds."""
        assert self.plan is not None
        if self.skill_id or self.robot_busy:
            return []
        if self.pending_replan is not None:
            reason, detail = self.pending_replan
            return self._replan(reason, detail)
        if self.index >= len(self.plan.steps):
            return self._replan(
                ReplanReason.PLAN_INVALID, "the plan ended but the goal does not hold"
            )
        step = self.plan.steps[self.index]
        action = self.problem.domain.actions[step.action]
        if not is_applicable(action, step.args, self.state, self.problem):
            return self._replan(
                ReplanReason.PRECONDITION_FALSE,
                f"({step.action} {' '.join(step.args)}): precondition false "
                f"at revision {self.revision}",
            )
        self.skill_count += 1
        self.skill_id = f"{self.skill_prefix or self.goal_id}/{self.skill_count}"
        self.skill_succeeded = False
        return [
            Emit(
                StepStarted(
                    plan_id=self.plan.plan_id, index=self.index, skill_id=self.skill_id, step=step
                )
            ),
            CallSkill(self.skill_id, step),
        ]

    def _effects_visible(self) -> bool:
        assert self.plan is not None
        step = self.plan.steps[self.index]
        facts = self.state.facts
        return from_wire(step.adds) <= facts and not (from_wire(step.deletes) & facts)

    def _step_done(self) -> list[Command]:
        assert self.plan is not None
        done = StepSucceeded(plan_id=self.plan.plan_id, index=self.index, skill_id=self.skill_id)
        self.index += 1
        self.skill_id, self.skill_succeeded = "", False
        return [Emit(done), *self._advance()]

    def _step_failed(self, reason: str, skill_id: str = "") -> list[Command]:
        assert self.plan is not None
        failed = StepFailed(
            plan_id=self.plan.plan_id,
            index=self.index,
            skill_id=skill_id or self.skill_id,
            reason=reason,
        )
        self.skill_id, self.skill_succeeded = "", False
        self.pending_replan = None
        return [Emit(failed), *self._replan(ReplanReason.STEP_FAILED, reason)]

    def _check_rest(self) -> list[Command]:
        """After a disturbance: keep the plan if its rest still reaches the goal."""
        assert self.plan is not None
        rest = self.plan.steps[self.index :]
        running = bool(self.skill_id) and not self.skill_succeeded
        if self.skill_succeeded:
            rest = rest[1:]  # done but its effects were disturbed: judge the rest as it is
        why = plan_reaches_goal(rest, self.state, self.problem, self.goal, first_is_running=running)
        if why is None:
            return []
        if running:
            self.pending_replan = (ReplanReason.PLAN_INVALID, why)
            return []
        if self.skill_succeeded:
            self.index += 1
            self.skill_id, self.skill_succeeded = "", False
        return self._replan(ReplanReason.PLAN_INVALID, why)

    def _replan(self, reason: ReplanReason, detail: str) -> list[Command]:
        self.pending_replan = None
        self.replans += 1
        if self.replans > self.max_replans:
            return self._finish(
                GoalFailed(
                    outcome=PlanOutcome.ERROR,
                    reason=f"gave up after {self.max_replans} replans; last: {detail}",
                )
            )
        old = self.plan.plan_id if self.plan else ""
        self.plan, self.phase = None, Phase.PLANNING
        return [
            Emit(Replanned(old_plan_id=old, reason=reason, detail=detail, revision=self.revision)),
            RequestPlan(self.revision),
        ]

    def _finish(self, event: ExecutionChange) -> list[Command]:
        self.phase = Phase.DONE
        return [Emit(event)]
