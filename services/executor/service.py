"""The executor service: goals in, plans from the planner, skills to the robot, events out.

The adapter keeps the world in step with the kb (applying each delta in revision order,
asking the kb for the whole state after a gap) and turns the commands of the current
`Execution` into bus calls. The active goal is kept in the run's folder, so a restarted
executor takes it up again and replans it from the world as it then is.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import msgspec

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
from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanRequest, PlanStep
from schemas.skills import (
    SIM_SKILL,
    SIM_SKILL_CANCEL,
    SIM_SKILL_EVENTS,
    SkillCall,
    SkillCancel,
    SkillEvent,
)
from schemas.world import KB_DELTA, WorldDelta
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
from services.world.mirror import WorldMirror
from services.world.resolve import InvalidGoal, refresh_goal, resolve_goal

log = logging.getLogger("refplan.executor")

SERVICE_PATIENCE_S = 30.0  # how long a restarting planner or robot is waited for
ACTIVE_GOAL_FILE = "active-goal.json"


class ActiveGoal(msgspec.Struct, frozen=True, kw_only=True):
    """The goal being worked on, as kept on disk; `attempt` counts executor restarts."""

    request: SubmitGoal
    attempt: int = 0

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
    ) -> None:
        self.bus = bus
        self.problem = problem
        self.max_replans = max_replans
        self.plan_timeout_s = plan_timeout_s
        self.folder = run_dir / "executor" if run_dir else None
        self.world = WorldMirror(bus, problem.init)
        self.execution: Execution | None = None
        self.request: SubmitGoal | None = None
        self.starting = ""  # a goal accepted whose execution has not begun yet

    # -- start-up ------------------------------------------------------------------------
    def start(self) -> None:
        self.bus.subscribe(KB_DELTA, self.on_delta)
        self.bus.subscribe(SIM_SKILL_EVENTS, self.on_skill_event)
        self.bus.serve(EXECUTOR_GOAL, self.on_goal)

    def resume(self) -> None:
        """Take up the goal a previous executor process was working on, if any."""
        path = self._active_path()
        if path is None or not path.exists():
            return
        active = msgspec.json.decode(path.read_bytes(), type=ActiveGoal)
        resumed = ActiveGoal(request=active.request, attempt=active.attempt + 1)
        log.info(
            "resuming goal %s after a restart (attempt %d)", active.request.goal_id, resumed.attempt
        )
        self._remember(resumed)
        self.bus.dispatcher.submit(lambda: self._begin(resumed))

    # -- inputs --------------------------------------------------------------------------
    def on_goal(self, message: SubmitGoal | CancelGoal, _key: str) -> GoalAccepted:
        match message:
            case SubmitGoal():
                return self._submit(message)
            case CancelGoal(goal_id=goal_id):
                if not self._active() or self.execution.goal_id != goal_id:  # type: ignore[union-attr]
                    raise ServiceError(ErrorCode.NOT_FOUND, f"no active goal {goal_id!r}")
                self._run(self.execution.cancel())
                return GoalAccepted(goal_id=goal_id)
        raise ServiceError(ErrorCode.INVALID, f"unexpected request {type(message).__name__}")

    def _submit(self, request: SubmitGoal) -> GoalAccepted:
        busy_with = self.starting or (self.execution.goal_id if self._active() else "")  # type: ignore[union-attr]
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
        return GoalAccepted(goal_id=request.goal_id, stamp_ns=request.stamp_ns)

    def _begin(self, active: ActiveGoal) -> None:
        request = active.request
        self.starting = ""
        if self.world.revision < 0 and not self.world.fetch():
            failed = GoalFailed(outcome=PlanOutcome.ERROR, reason="the kb is not reachable")
            self._emit_for(request.goal_id, [Emit(failed)])
            self._forget()
            return
        resolved = resolve_goal(request.goal, self.problem.with_init(self.world.state))
        self.request = request
        self.execution = Execution(
            goal_id=request.goal_id,
            goal=resolved,
            problem=self.problem,
            state=self.world.state,
            revision=self.world.revision,
            max_replans=self.max_replans,
        )
        self._run(self.execution.start())

    def on_delta(self, delta: WorldDelta, _key: str) -> None:
        if self.world.apply(delta) and self._active():
            assert self.execution is not None
            self._run(
                self.execution.on_world(self.world.state, self.world.revision, delta.expected)
            )

    def on_skill_event(self, event: SkillEvent, _key: str) -> None:
        if self._active():
            assert self.execution is not None
            self._run(self.execution.on_skill_event(event))

    def _active(self) -> bool:
        return self.execution is not None and self.execution.phase is not Phase.DONE

    # -- commands ------------------------------------------------------------------------
    def _run(self, commands: list[Command]) -> None:
        execution = self.execution
        assert execution is not None
        queue = list(commands)
        while queue:
            command = queue.pop(0)
            match command:
                case Emit():
                    self._emit_for(execution.goal_id, [command])
                case RequestPlan(revision=revision):
                    queue.extend(self._plan(execution, revision))
                case CallSkill(skill_id=skill_id, step=step):
                    queue.extend(self._call_skill(execution, skill_id, step))
                case CancelSkill(skill_id=skill_id):
                    self._cancel_skill(skill_id)
        if execution.phase is Phase.DONE:
            self._forget()

    def _plan(self, execution: Execution, revision: int) -> list[Command]:
        assert self.request is not None
        # The arguments chosen by description are re-evaluated in the world as it is now.
        world = self.problem.with_init(self.world.state)
        try:
            refreshed = refresh_goal(self.request.goal, world)
            execution.goal = resolve_goal(refreshed.goal, world)
        except InvalidGoal as error:
            return execution.on_plan_error(PlanOutcome.INVALID_GOAL, str(error))
        for change in refreshed.changes:
            log.info("%s: %s", execution.goal_id, change)
        request = PlanRequest(
            stamp_ns=self.bus.handling_stamp_ns,
            domain=self.problem.domain.name,
            revision=revision,
            goal=refreshed.goal,
            goal_id=execution.goal_id,
        )
        try:
            reply = self.bus.request_until_served(
                PLANNER_PLAN, request, timeout_s=self.plan_timeout_s, patience_s=SERVICE_PATIENCE_S
            )
        except RequestError as error:
            detail = f"{error.code.value}: {error.reply.detail}"
            return execution.on_plan_error(PlanOutcome.ERROR, f"the planner failed: {detail}")
        return execution.on_plan(reply)

    def _call_skill(self, execution: Execution, skill_id: str, step: PlanStep) -> list[Command]:
        call = SkillCall(
            stamp_ns=self.bus.handling_stamp_ns,
            skill_id=skill_id,
            action=step.action,
            args=step.args,
            plan_id=execution.plan.plan_id if execution.plan else "",
            goal_id=execution.goal_id,
        )
        try:
            self.bus.request_until_served(
                SIM_SKILL, call, timeout_s=10.0, patience_s=SERVICE_PATIENCE_S
            )
        except RequestError as error:
            busy = error.code is ErrorCode.CONFLICT
            return execution.on_skill_rejected(skill_id, error.reply.detail, busy)
        return []

    def _cancel_skill(self, skill_id: str) -> None:
        try:
            self.bus.request(SIM_SKILL_CANCEL, SkillCancel(skill_id=skill_id), timeout_s=10.0)
        except RequestError as error:  # it may have ended meanwhile: nothing to stop
            log.info("cancel of skill %s: %s", skill_id, error.reply.detail)

    def _emit_for(self, goal_id: str, commands: list[Emit]) -> None:
        for command in commands:
            log.info("%s: %s", goal_id, type(command.event).__name__)
            self.bus.publish(
                EXECUTOR_EVENTS,
                ExecutionEvent(
                    stamp_ns=self.bus.handling_stamp_ns,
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
