"""The executor service: goals in, plans from the planner, skills to the robot, events out.

The adapter keeps the world in step with the kb (applying each delta in revision order,
asking the kb for the whole state after a gap) and turns the commands of the current
`Execution` into bus calls. The active goal is kept in the run's folder, so a restarted
executor takes it up again and replans it from the world as it then is, with skill ids
that cannot collide with its predecessor's.

Rules:
- No handler waits for another service: plan requests, skill calls and skill cancels are
  issued in the background (`request_in_background`) and their answers come back as
  inputs, tied to the execution that asked; so cancels, deltas and status are answered
  while Fast Downward runs.
- A planner or robot that is restarting or busy (UNAVAILABLE, TIMEOUT) is asked again
  for up to `SERVICE_PATIENCE_S`; the goal then fails saying how long it waited.
- Time is the robot's: `sim/clock` drives skill deadlines and stamps every event.
- The robot's health token (`health/<robot>`) tells when it went away and came back; one
  that stays away `ROBOT_PATIENCE_S` ends the goal.
- What no other recorded message places is said on `inputs/executor` as it is taken
  (`schemas.taken`): each plan reply, each change of the robot's token, and at start the
  goal taken up from the run's folder; so decision replay gives a replayed executor the
  same inputs at the same places, and re-creates a restarted one where it restarted.
"""

from __future__ import annotations

import logging
import os
import threading
from pathlib import Path

import msgspec

from schemas.clock import CLOCK, Clock
from schemas.errors import ErrorCode
from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    CancelGoal,
    ExecutionEvent,
    GoalAccepted,
    GoalFailed,
    SubmitGoal,
)
from schemas.health import HEALTH
from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanReply, PlanRequest, PlanStep
from schemas.skills import (
    SIM_SKILL,
    SIM_SKILL_CANCEL,
    SIM_SKILL_EVENTS,
    SkillCall,
    SkillCancel,
    SkillEvent,
)
from schemas.taken import TAKEN_INPUTS, ReplyTaken, Started, TakenChange, TakenInput, TokenSeen
from schemas.world import KB_DELTA, WorldDelta
from services.executor.deadlines import SkillBudgets
from services.executor.execution import (
    CallSkill,
    CancelSkill,
    Command,
    Emit,
    Execution,
    Phase,
    RequestPlan,
)
from services.pddl import Problem
from services.runtime.bus import Bus, RequestError, ServiceError
from services.runtime.inflight import request_in_background
from services.world.mirror import WorldMirror
from services.world.resolve import InvalidGoal, refresh_goal, resolve_goal

log = logging.getLogger("refplan.executor")

SERVICE_PATIENCE_S = 30.0  # how long a restarting or busy planner or robot is asked again
ROBOT_PATIENCE_S = 30.0  # how long a robot whose health token went away is waited for
SKILL_CALL_TIMEOUT_S = 10.0
ACTIVE_GOAL_FILE = "active-goal.json"
DEFAULT_ROBOT = "skills"
SERVICE = "executor"


class ActiveGoal(msgspec.Struct, frozen=True, kw_only=True):
    """The goal being worked on, as kept on disk; `attempt` counts executor restarts,
    `steps` the steps dispatched so far (numbering goes on after a restart)."""

    request: SubmitGoal
    attempt: int = 0
    steps: int = 0

    @property
    def skill_prefix(self) -> str:
        # Skills of an earlier attempt may still run: new ids must not collide with them.
        goal_id = self.request.goal_id
        return goal_id if self.attempt == 0 else f"{goal_id}~{self.attempt}"


class ExecutorService:
    def __init__(
        self,
        bus: Bus,
        problem: Problem,
        *,
        run_dir: Path | None = None,
        max_replans: int = 10,
        plan_timeout_s: float = 60.0,
        budgets: SkillBudgets | None = None,
        robot: str = DEFAULT_ROBOT,
        service_patience_s: float = SERVICE_PATIENCE_S,
        robot_patience_s: float = ROBOT_PATIENCE_S,
    ) -> None:
        self.bus = bus
        self.problem = problem
        self.max_replans = max_replans
        self.plan_timeout_s = plan_timeout_s
        self.budgets = budgets or SkillBudgets()
        self.robot = robot
        self.service_patience_s = service_patience_s
        self.robot_patience_s = robot_patience_s
        self.folder = run_dir / "executor" if run_dir else None
        self.world = WorldMirror(bus, problem.init)
        self.execution: Execution | None = None
        self.active: ActiveGoal | None = None
        self.starting = ""  # a goal accepted whose execution has not begun yet
        self.sim_ns = 0  # the latest sim time seen (clock, deltas, skill events)
        self.clock_seen = False
        self.robot_up = True
        self._robot_timer: threading.Timer | None = None

    # -- start-up ------------------------------------------------------------------------
    def start(self) -> None:
        self.bus.subscribe(KB_DELTA, self.on_delta)
        self.bus.subscribe(SIM_SKILL_EVENTS, self.on_skill_event)
        self.bus.subscribe(CLOCK, self.on_clock)
        self.bus.watch_tokens(self.bus.key(HEALTH, self.robot), self.on_robot_token)
        self.bus.serve(EXECUTOR_GOAL, self.on_goal)

    def stop(self) -> None:
        if self._robot_timer is not None:
            self._robot_timer.cancel()

    def resume(self) -> None:
        """Take up the goal a previous executor process was working on, if any."""
        path = self._active_path()
        previous = None
        if path is not None and path.exists():
            previous = msgspec.json.decode(path.read_bytes(), type=ActiveGoal)
        self.take_up(previous)

    def take_up(self, previous: ActiveGoal | None) -> None:
        """Start taking inputs as the executor after one that left `previous` (None: no
        goal); said on `inputs/executor` first, so replay re-creates this process here."""
        self._took(Started(resumed=None if previous is None else msgspec.to_builtins(previous)))
        if previous is None:
            return
        active = previous
        resumed = ActiveGoal(request=active.request, attempt=active.attempt + 1, steps=active.steps)
        log.info(
            "resuming goal %s after a restart (attempt %d)", active.request.goal_id, resumed.attempt
        )
        self._remember(resumed)
        self.starting = resumed.request.goal_id
        self.bus.dispatcher.submit(lambda: self._begin(resumed))

    # -- inputs --------------------------------------------------------------------------
    def on_goal(self, message: SubmitGoal | CancelGoal, _key: str) -> GoalAccepted:
        match message:
            case SubmitGoal():
                return self._submit(message)
            case CancelGoal(goal_id=goal_id):
                execution = self.execution
                if execution is None or not self._active() or execution.goal_id != goal_id:
                    raise ServiceError(ErrorCode.NOT_FOUND, f"no active goal {goal_id!r}")
                self._run(execution, execution.cancel())
                return GoalAccepted(goal_id=goal_id, stamp_ns=self.sim_ns)
        raise ServiceError(ErrorCode.INVALID, f"unexpected request {type(message).__name__}")

    def _submit(self, request: SubmitGoal) -> GoalAccepted:
        running = self.execution.goal_id if self.execution and self._active() else ""
        busy_with = self.starting or running
        if busy_with:
            raise ServiceError(ErrorCode.CONFLICT, f"busy with goal {busy_with!r}; cancel it first")
        if not request.goal_id:
            raise ServiceError(ErrorCode.INVALID, "a goal needs a goal_id")
        try:
            resolve_goal(request.goal, self.problem)
        except InvalidGoal as error:
            raise ServiceError(ErrorCode.INVALID, f"goal {request.goal_id!r}: {error}") from None
        active = ActiveGoal(request=request)
        self._remember(active)
        # Reply first; planning starts right after, on the same dispatcher.
        self.starting = request.goal_id
        self.bus.dispatcher.submit(lambda: self._begin(active))
        return GoalAccepted(goal_id=request.goal_id, stamp_ns=self.sim_ns)

    def _begin(self, active: ActiveGoal) -> None:
        request = active.request
        self.starting = ""
        if self.world.revision < 0 and not self.world.fetch():
            failed = GoalFailed(outcome=PlanOutcome.ERROR, reason="the kb is not reachable")
            self._emit(request.goal_id, Emit(failed))
            self._forget()
            return
        resolved = resolve_goal(request.goal, self.problem.with_init(self.world.state))
        self.active = active
        execution = Execution(
            goal_id=request.goal_id,
            goal=resolved,
            problem=self.problem,
            state=self.world.state,
            revision=self.world.revision,
            max_replans=self.max_replans,
            skill_prefix=active.skill_prefix,
            skill_count=active.steps,
            budgets=self.budgets,
            now_ns=self.sim_ns if self.clock_seen else None,
            robot_up=self.robot_up,
        )
        self.execution = execution
        self._run(execution, execution.start())

    def on_delta(self, delta: WorldDelta, _key: str) -> None:
        self.sim_ns = max(self.sim_ns, delta.stamp_ns)
        if self.world.apply(delta) and self._active():
            assert self.execution is not None
            execution = self.execution
            self._sim_time_seen(execution, delta.stamp_ns)
            self._run(execution, execution.on_delta(self.world.state, self.world.revision, delta))

    def on_skill_event(self, event: SkillEvent, _key: str) -> None:
        self.sim_ns = max(self.sim_ns, event.stamp_ns)
        if self.execution is not None and self._active():
            execution = self.execution
            self._sim_time_seen(execution, event.stamp_ns)
            self._run(execution, execution.on_skill_event(event))

    def on_clock(self, clock: Clock, _key: str) -> None:
        self.sim_ns, self.clock_seen = max(self.sim_ns, clock.stamp_ns), True
        if self.execution is not None and self._active():
            self._run(self.execution, self.execution.on_clock(clock.stamp_ns))

    def _sim_time_seen(self, execution: Execution, stamp_ns: int) -> None:
        # A delta or skill event is stamped with the robot's sim time as its clock tick of
        # the same step is: whichever of them arrives first, the step's time is known, so a
        # deadline set next never depends on how two messages of one step raced.
        if self.clock_seen and stamp_ns > 0:
            self._run(execution, execution.on_clock(stamp_ns))

    def on_robot_token(self, key: str, alive: bool) -> None:
        if alive == self.robot_up:
            return
        self._took(TokenSeen(key=key, alive=alive))
        self.robot_up = alive
        log.info("robot %s %s", self.robot, "is back" if alive else "went away")
        if self._robot_timer is not None:
            self._robot_timer.cancel()
            self._robot_timer = None
        if not alive:  # wall time: how long a restart may take is not a sim-time matter
            timer = threading.Timer(
                self.robot_patience_s,
                lambda: self.bus.dispatcher.submit(self._on_robot_patience_over),
            )
            timer.daemon = True
            timer.start()
            self._robot_timer = timer
        if self.execution is not None and self._active():
            self._run(self.execution, self.execution.on_robot(alive))

    def _on_robot_patience_over(self) -> None:
        if self.robot_up or self.execution is None or not self._active():
            return
        reason = f"the robot ({self.robot}) has been gone for {self.robot_patience_s:g} s"
        self._run(self.execution, self.execution.on_robot_lost(reason))

    def _active(self) -> bool:
        return self.execution is not None and self.execution.phase is not Phase.DONE

    # -- commands ------------------------------------------------------------------------
    def _run(self, execution: Execution, commands: list[Command]) -> None:
        """Carry out `commands` of `execution`; answers of requests come back later as
        inputs, and are dropped if by then another execution is the current one."""
        queue = list(commands)
        while queue:
            command = queue.pop(0)
            match command:
                case Emit():
                    self._emit(execution.goal_id, command)
                case RequestPlan(revision=revision):
                    queue.extend(self._plan(execution, revision))
                case CallSkill():
                    self._call_skill(execution, command)
                case CancelSkill(skill_id=skill_id):
                    self._cancel_skill(skill_id)
        if execution.phase is Phase.DONE and execution is self.execution:
            self._forget()

    def _current(self, execution: Execution) -> bool:
        return execution is self.execution and execution.phase is not Phase.DONE

    def _plan(self, execution: Execution, revision: int) -> list[Command]:
        assert self.active is not None
        # The arguments chosen by description are re-evaluated in the world as it is now.
        world = self.problem.with_init(self.world.state)
        try:
            refreshed = refresh_goal(self.active.request.goal, world)
            execution.goal = resolve_goal(refreshed.goal, world)
        except InvalidGoal as error:
            return execution.on_plan_error(PlanOutcome.INVALID_GOAL, str(error))
        for change in refreshed.changes:
            log.info("%s: %s", execution.goal_id, change)
        request = PlanRequest(
            stamp_ns=self.sim_ns,
            domain=self.problem.domain.name,
            revision=revision,
            goal=refreshed.goal,
            goal_id=execution.goal_id,
        )
        patience_s = self.service_patience_s

        plan_key = self.bus.key(PLANNER_PLAN)

        def on_reply(reply: PlanReply) -> None:
            self._took(ReplyTaken(key=plan_key, request=msgspec.to_builtins(request)))
            if self._current(execution):
                self._run(execution, execution.on_plan(reply))

        def on_error(error: RequestError) -> None:
            self._took(ReplyTaken(key=plan_key, request=msgspec.to_builtins(request), ok=False))
            if not self._current(execution):
                return
            detail = f"{error.code.value}: {error.reply.detail}"
            if error.code in (ErrorCode.TIMEOUT, ErrorCode.UNAVAILABLE):
                detail += f" (asked again for {patience_s:g} s)"
            self._run(
                execution,
                execution.on_plan_error(PlanOutcome.ERROR, f"the planner failed: {detail}"),
            )

        request_in_background(
            self.bus,
            PLANNER_PLAN,
            request,
            on_reply=on_reply,
            on_error=on_error,
            timeout_s=self.plan_timeout_s,
            patience_s=patience_s,
        )
        return []

    def _call_skill(self, execution: Execution, command: CallSkill) -> None:
        step: PlanStep = command.step
        call = SkillCall(
            stamp_ns=self.sim_ns,
            skill_id=command.skill_id,
            action=step.action,
            args=step.args,
            plan_id=execution.plan.plan_id if execution.plan else "",
            goal_id=execution.goal_id,
            deadline_ns=command.deadline_ns,
        )
        if self.active is not None:  # numbering and ids go on after a restart
            self.active = msgspec.structs.replace(self.active, steps=execution.skill_count)
            self._remember(self.active)

        def on_error(error: RequestError) -> None:
            if self._current(execution):
                busy = error.code is ErrorCode.CONFLICT
                self._run(
                    execution, execution.on_skill_rejected(call.skill_id, error.reply.detail, busy)
                )

        request_in_background(
            self.bus,
            SIM_SKILL,
            call,
            on_reply=lambda _accepted: None,  # its events tell the rest
            on_error=on_error,
            timeout_s=SKILL_CALL_TIMEOUT_S,
            patience_s=self.service_patience_s,
        )

    def _cancel_skill(self, skill_id: str) -> None:
        def on_error(error: RequestError) -> None:  # it may have ended: nothing to stop
            log.info("cancel of skill %s: %s", skill_id, error.reply.detail)

        request_in_background(
            self.bus,
            SIM_SKILL_CANCEL,
            SkillCancel(stamp_ns=self.sim_ns, skill_id=skill_id),
            on_reply=lambda _cancelled: None,
            on_error=on_error,
            timeout_s=SKILL_CALL_TIMEOUT_S,
        )

    def _took(self, change: TakenChange) -> None:
        """Say where this input was taken: after the sim time and revision seen so far."""
        service = self.bus.service or SERVICE
        taken = TakenInput(
            stamp_ns=self.sim_ns, service=service, input=change, revision=self.world.revision
        )
        self.bus.publish(TAKEN_INPUTS, taken, service)

    def _emit(self, goal_id: str, command: Emit) -> None:
        log.info("%s: %s", goal_id, type(command.event).__name__)
        self.bus.publish(
            EXECUTOR_EVENTS,
            ExecutionEvent(
                stamp_ns=self.sim_ns,
                goal_id=goal_id,
                event=command.event,
                run_id=os.environ.get("REFPLAN_RUN_ID", ""),
            ),
        )

    # -- the active goal on disk ---------------------------------------------------------
    def _active_path(self) -> Path | None:
        return self.folder / ACTIVE_GOAL_FILE if self.folder else None

    def _remember(self, active: ActiveGoal) -> None:
        path = self._active_path()
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(msgspec.json.encode(active))
            os.replace(tmp, path)

    def _forget(self) -> None:
        path = self._active_path()
        if path is not None:
            path.unlink(missing_ok=True)
