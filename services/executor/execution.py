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
  goal replanned — at once when no skill runs, else as soon as the running one ends (a
  drive is not cut short: the kb would keep the robot where the drive began); a later
  change that makes the rest reach the goal again calls that replan off. A change a
  camera saw (news to the robot) that falsifies the running step's precondition stops
  that skill and replans at once: it cannot succeed (a robot that reports a change itself
  fails its own skill).
- A failed step is replanned from the state it left. A step that failed twice in a row
  on the same kb revision (the world did not change) is not dispatched a third time: a
  new plan that starts with it again on that revision ends the goal as failed, with the
  step's reason (the robot would only repeat what cannot succeed).
- The execution ends as soon as the goal holds, also when the world made it true (then a
  skill still running is stopped: nothing is left for it to do), and fails with the
  planner's reason when no plan exists; after `max_replans` replans it gives up.
- Robot faults (the skill contract): a skill that has not ended (or whose effects have
  not shown) by its deadline in sim time (`SkillBudgets`, counted on `sim/clock`) is
  cancelled and its step failed; a robot whose health token went away and came back
  fails the step that ran ("robot restarted during ..."); while the robot is away
  nothing is dispatched, and a robot that stays away ends the goal. So a goal never
  waits without a bound.
- A step's deadline counts from the stamps of the messages that let it start, never from
  the order they came in: after a step done, from the later of its SUCCEEDED event and
  the kb revision showing its effects (the robot publishes its end only once the kb took
  the effects, its clock running on, and the two reach the executor in either order);
  after a plan or the robot's return, from the latest sim time.
- Steps are numbered across replans (and, through `skill_count`, executor restarts).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from schemas.execution import (
    ExecutionChange,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    PlanStarted,
    Replanned,
    ReplanReason,
    StepFailed,
    StepFailure,
    StepStarted,
    StepSucceeded,
)
from schemas.plans import PlanOutcome, PlanReply, PlanStep
from schemas.skills import SkillEvent, SkillStatus
from schemas.world import DeltaCause, WorldDelta
from services.executor.deadlines import NS_PER_S, SkillBudgets
from services.executor.plan_check import plan_reaches_goal, step_applicable
from services.pddl import Problem, State
from services.pddl.semantics import is_applicable
from services.world.facts import from_wire
from services.world.resolve import ResolvedGoal

DEFAULT_MAX_REPLANS = 10
REPEATED_FAILURES = 2  # a step failing this often on one kb revision is not run again


@dataclass(frozen=True)
class RequestPlan:
    revision: int


@dataclass(frozen=True)
class CallSkill:
    skill_id: str
    step: PlanStep
    deadline_ns: int = 0  # 0: not known yet (no clock seen)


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


@dataclass
class Execution:
    goal_id: str
    goal: ResolvedGoal
    problem: Problem
    state: State
    revision: int
    max_replans: int = DEFAULT_MAX_REPLANS
    skill_prefix: str = ""  # skill ids are <prefix>/<n>; default: the goal id
    skill_count: int = 0  # steps dispatched so far (by earlier executor processes too)
    budgets: SkillBudgets = field(default_factory=SkillBudgets)
    now_ns: int | None = None  # the latest sim time on `sim/clock`; None: none seen yet
    state_ns: int = 0  # the stamp of the kb revision in hand (0: none stamped)
    robot_up: bool = True  # its health token is there (assumed until seen to go away)
    phase: Phase = Phase.PLANNING
    plan: PlanReply | None = None
    index: int = 0  # the step being executed or next
    skill_id: str = ""  # the running skill, "" if none
    skill_succeeded: bool = False  # ... and is only waiting for its effects to show
    succeeded_ns: int = 0  # ... the stamp of its SUCCEEDED event
    number: int = 0  # the goal-wide number of the step being executed
    deadline_ns: int | None = None  # ... by which it must be done (None: not yet known)
    replans: int = 0
    pending_replan: tuple[ReplanReason, str] | None = None
    robot_busy: bool = False  # a dispatch was refused because another skill runs
    # The step that failed last, the kb revision it failed on and how often in a row it
    # failed there (see `_repeats_failure`).
    failed_step: tuple[PlanStep, int] | None = None
    failed_times: int = 0
    failed_reason: str = ""
    interrupted: str = ""  # the skill that ran when the robot went away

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
        repeated = self._repeats_failure(reply)
        if repeated:
            return self._finish(GoalFailed(outcome=PlanOutcome.ERROR, reason=repeated))
        self.plan, self.index, self.phase = reply, 0, Phase.STEPPING
        commands: list[Command] = [
            Emit(PlanStarted(plan_id=reply.plan_id, steps=reply.steps, revision=reply.revision))
        ]
        return commands + self._advance()

    def on_plan_error(self, outcome: PlanOutcome, reason: str) -> list[Command]:
        if self.phase is not Phase.PLANNING:
            return []
        return self._finish(GoalFailed(outcome=outcome, reason=reason))

    def on_world(
        self,
        state: State,
        revision: int,
        expected: bool,
        *,
        perceived: bool = False,
        stamp_ns: int = 0,
    ) -> list[Command]:
        """A new kb revision, stamped `stamp_ns`; `expected`: every change was an effect of
        this execution's running skill (the caller checks the delta's skill id);
        `perceived`: the change is what a camera saw, news the robot does not have."""
        self.state, self.revision = state, revision
        self.state_ns = max(self.state_ns, stamp_ns)
        if self.phase is Phase.DONE:
            return []
        if self.goal.holds_in(state, self.problem):
            if expected and self.skill_id and self._effects_visible():
                # The running step's own effects reached the goal: that step is done.
                assert self.plan is not None
                done = StepSucceeded(
                    plan_id=self.plan.plan_id,
                    index=self.index,
                    skill_id=self.skill_id,
                    number=self.number,
                )
                return [Emit(done), *self._finish(GoalReached(revision=revision))]
            by_world = not expected or self.plan is None
            # Someone else reached the goal: the step still running has nothing left to do.
            running = self.skill_id if self.skill_id and not self.skill_succeeded else ""
            stop: list[Command] = [CancelSkill(running)] if by_world and running else []
            return stop + self._finish(GoalReached(revision=revision, by_world=by_world))
        if self.phase is Phase.PLANNING:
            return []  # the reply is checked against the latest state when it comes
        if self.skill_succeeded and self._effects_visible():
            return self._step_done()
        if expected:
            return []
        return self._check_rest(perceived)

    def on_delta(self, state: State, revision: int, delta: WorldDelta) -> list[Command]:
        """`on_world` for the kb's `delta` that led to `state` at `revision`."""
        perceived = delta.cause is DeltaCause.PERCEPTION
        return self.on_world(
            state, revision, delta.expected, perceived=perceived, stamp_ns=delta.stamp_ns
        )

    def on_skill_event(self, event: SkillEvent) -> list[Command]:
        if self.phase is Phase.DONE:
            return []
        if event.skill_id != self.skill_id:
            if self.robot_busy and event.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED):
                self.robot_busy = False  # the robot is free again: dispatch what was refused
                return self._advance(event.stamp_ns)
            return []
        match event.status:
            case SkillStatus.SUCCEEDED:
                self.skill_succeeded, self.succeeded_ns = True, event.stamp_ns
                return self._step_done() if self._effects_visible() else []
            case SkillStatus.FAILED:
                return self._step_failed(
                    event.reason or "the skill failed", StepFailure.SKILL_FAILED
                )
        return []

    def on_skill_rejected(self, skill_id: str, reason: str, busy: bool) -> list[Command]:
        """The robot refused the call: busy (wait for it) or unable (replan)."""
        if skill_id != self.skill_id or self.phase is Phase.DONE:
            return []
        self.skill_id = ""
        if busy:
            self.robot_busy = True
            return []
        return self._step_failed(reason, StepFailure.REFUSED, skill_id)

    def on_clock(self, now_ns: int) -> list[Command]:
        """Sim time moved on: give up on a step whose deadline has passed."""
        self.now_ns = now_ns if self.now_ns is None else max(self.now_ns, now_ns)
        if self.phase is not Phase.STEPPING or not (self.skill_id or self.robot_busy):
            return []
        if self.deadline_ns is None:  # dispatched before any clock was seen: count from now
            self.deadline_ns = self.now_ns + self._budget_ns()
            return []
        if self.now_ns <= self.deadline_ns:
            return []
        budget = f"its deadline ({self._budget_s():g} s of sim time)"
        what = self._step_text()
        if self.robot_busy:
            self.robot_busy = False
            reason = f"{what}: the robot stayed busy with another skill past {budget}"
            return self._step_failed(reason, StepFailure.DEADLINE, self._skill_name())
        if self.skill_succeeded:
            reason = f"{what} succeeded, but its effects did not show in the kb by {budget}"
            return self._step_failed(reason, StepFailure.DEADLINE)
        stop: list[Command] = [CancelSkill(self.skill_id)]
        reason = f"{what} did not end by {budget}"
        return stop + self._step_failed(reason, StepFailure.DEADLINE)

    def on_robot(self, alive: bool) -> list[Command]:
        """The robot's health token came or went. A robot that came back is a new one:
        the skill that ran when it went away will never end, so its step fails."""
        if alive is self.robot_up:
            return []
        self.robot_up = alive
        if not alive:
            if self.skill_id and not self.skill_succeeded:
                self.interrupted = self.skill_id
            return []
        interrupted, self.interrupted = self.interrupted, ""
        self.robot_busy = False  # the new robot runs nothing
        if self.phase is not Phase.STEPPING:
            return []
        if interrupted and interrupted == self.skill_id and not self.skill_succeeded:
            reason = f"robot restarted during {self._step_text()}"
            stop: list[Command] = [CancelSkill(interrupted)]  # in case a retried call got in
            return stop + self._step_failed(reason, StepFailure.ROBOT_RESTARTED)
        return self._advance()

    def on_robot_lost(self, reason: str) -> list[Command]:
        """The robot stayed away longer than the caller waits for a restart."""
        if self.phase is Phase.DONE or self.robot_up:
            return []
        return self._finish(GoalFailed(outcome=PlanOutcome.ERROR, reason=reason))

    def cancel(self) -> list[Command]:
        """End the execution; a skill still running is stopped."""
        if self.phase is Phase.DONE:
            return []
        running = self.skill_id if self.skill_id and not self.skill_succeeded else ""
        stop: list[Command] = [CancelSkill(running)] if running else []
        return stop + self._finish(GoalCancelled())

    # -- decisions -----------------------------------------------------------------------
    def _advance(self, since_ns: int = 0) -> list[Command]:
        """Dispatch the next step, if nothing runs and its precondition holds; its deadline
        counts from `since_ns` (0: from the latest sim time)."""
        assert self.plan is not None
        if self.skill_id or self.robot_busy or not self.robot_up:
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
        self.number = self.skill_count
        self.skill_id = self._skill_name()
        self.skill_succeeded = False
        base_ns = since_ns or self.now_ns
        self.deadline_ns = None if base_ns is None else base_ns + self._budget_ns()
        started = StepStarted(
            plan_id=self.plan.plan_id,
            index=self.index,
            skill_id=self.skill_id,
            step=step,
            number=self.number,
            deadline_ns=self.deadline_ns or 0,
        )
        return [Emit(started), CallSkill(self.skill_id, step, self.deadline_ns or 0)]

    def _skill_name(self) -> str:
        return f"{self.skill_prefix or self.goal_id}/{self.number}"

    def _step_text(self) -> str:
        assert self.plan is not None
        step = self.plan.steps[self.index]
        return f"({' '.join((step.action, *step.args))})"

    def _budget_ns(self) -> int:
        assert self.plan is not None
        return self.budgets.budget_ns(self.plan.steps[self.index].action)

    def _budget_s(self) -> float:
        return self._budget_ns() / NS_PER_S

    def _effects_visible(self) -> bool:
        assert self.plan is not None
        step = self.plan.steps[self.index]
        facts = self.state.facts
        return from_wire(step.adds) <= facts and not (from_wire(step.deletes) & facts)

    def _step_done(self) -> list[Command]:
        """The step succeeded and its effects show: the next one starts when the later of
        the two messages says (their stamps, whichever came first)."""
        assert self.plan is not None
        done = StepSucceeded(
            plan_id=self.plan.plan_id, index=self.index, skill_id=self.skill_id, number=self.number
        )
        since_ns = max(self.succeeded_ns, self.state_ns)
        self.index += 1
        self.skill_id, self.skill_succeeded, self.deadline_ns = "", False, None
        return [Emit(done), *self._advance(since_ns)]

    def _step_failed(self, reason: str, failure: StepFailure, skill_id: str = "") -> list[Command]:
        assert self.plan is not None
        failed = StepFailed(
            plan_id=self.plan.plan_id,
            index=self.index,
            skill_id=skill_id or self.skill_id,
            reason=reason,
            number=self.number,
            failure=failure,
        )
        self.skill_id, self.skill_succeeded, self.deadline_ns = "", False, None
        self.pending_replan = None
        key = (self.plan.steps[self.index], self.revision)
        self.failed_times = self.failed_times + 1 if key == self.failed_step else 1
        self.failed_step, self.failed_reason = key, reason
        return [Emit(failed), *self._replan(ReplanReason.STEP_FAILED, reason)]

    def _repeats_failure(self, reply: PlanReply) -> str:
        """Why `reply` must not be executed: its first step failed twice in a row on the
        kb revision it would run on now ("" if it may run)."""
        if self.failed_step is None or self.failed_times < REPEATED_FAILURES or not reply.steps:
            return ""
        step, revision = self.failed_step
        if reply.steps[0] != step or revision != self.revision:
            return ""
        text = f"({' '.join((step.action, *step.args))})"
        return (
            f"{text} failed {self.failed_times} times on the unchanged world (kb revision "
            f"{revision}) and the new plan would run it again; last: {self.failed_reason}"
        )

    def _check_rest(self, perceived: bool) -> list[Command]:
        """After a disturbance: keep the plan if its rest still reaches the goal."""
        assert self.plan is not None
        rest = self.plan.steps[self.index :]
        running = bool(self.skill_id) and not self.skill_succeeded
        if running and perceived and not step_applicable(rest[0], self.state, self.problem):
            return self._stop_doomed_step()
        if self.skill_succeeded:
            rest = rest[1:]  # done but its effects were disturbed: judge the rest as it is
        why = plan_reaches_goal(rest, self.state, self.problem, self.goal, first_is_running=running)
        if why is None:
            self.pending_replan = None  # a later change put back what an earlier one broke
            return []
        if running:
            self.pending_replan = (ReplanReason.PLAN_INVALID, why)
            return []
        if self.skill_succeeded:
            self.index += 1
            self.skill_id, self.skill_succeeded, self.deadline_ns = "", False, None
        return self._replan(ReplanReason.PLAN_INVALID, why)

    def _stop_doomed_step(self) -> list[Command]:
        """A camera saw the running step's precondition go (the cup left the shelf the
        grasp reaches into): the robot does not know, and its skill cannot succeed; stop
        it and replan now rather than when it has failed by itself."""
        stopped, what = self.skill_id, self._step_text()
        self.skill_id, self.deadline_ns = "", None
        detail = f"{what} stopped: its precondition no longer holds at revision {self.revision}"
        return [CancelSkill(stopped), *self._replan(ReplanReason.PLAN_INVALID, detail)]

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
