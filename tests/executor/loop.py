"""An in-process closed loop for tests: kb, planner, symbolic robot and one Execution,
driven step by step without a bus, so each scenario is exact and fast."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from schemas.disturb import Disturbance
from schemas.execution import ExecutionChange
from schemas.goals import Goal
from schemas.plans import PlanReply
from schemas.skills import SkillCall, SkillEvent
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
from services.kb.knowledge import KnowledgeBase
from services.pddl import Problem, load_domain, load_problem
from services.planner.planning import Planner
from services.skills.symbolic import SymbolicRobot
from services.world.resolve import resolve_goal
from services.world.robot import SkillUpdate, WorldChange
from services.world.robot_journal import RobotMemory

REPO = Path(__file__).resolve().parents[2]
DOMAIN = load_domain(REPO / "domains" / "household" / "domain.pddl")
FETCH = load_problem(REPO / "domains" / "household" / "problems" / "fetch-cup.pddl", DOMAIN)


@dataclass
class Loop:
    goal: Goal
    problem: Problem = FETCH
    disturbances: tuple[Disturbance, ...] = ()
    failures: dict[str, set[int]] = field(default_factory=dict)
    durations: dict[str, int] = field(default_factory=lambda: {"*": 3})  # steps per skill
    budgets: SkillBudgets = field(default_factory=SkillBudgets)
    dt_ns: int = 50_000_000  # sim time per robot step, fed to the executor as its clock
    skill_prefix: str = ""
    skill_count: int = 0
    events: list[ExecutionChange] = field(default_factory=list)
    calls: list[SkillCall] = field(default_factory=list)
    cancels: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.kb = KnowledgeBase(self.problem.domain, self.problem)
        self.planner = Planner(self.problem)
        self.robot = SymbolicRobot(self.problem, self.durations, self.failures)
        for disturbance in self.disturbances:
            self.robot.disturb(disturbance)
        self.execution = Execution(
            goal_id="g",
            goal=resolve_goal(self.goal, self.problem),
            problem=self.problem,
            state=self.kb.state,
            revision=0,
            budgets=self.budgets,
            skill_prefix=self.skill_prefix,
            skill_count=self.skill_count,
            now_ns=0,
        )

    def run(self, max_steps: int = 500) -> list[ExecutionChange]:
        self._do(self.execution.start())
        for _ in range(max_steps):
            if self.execution.phase is Phase.DONE:
                break
            self.tick()
        return self.events

    def tick(self) -> None:
        """One robot step, then its clock to the executor (as the skill server does)."""
        outputs = self.robot.advance()
        self._do(self.execution.on_clock(self.robot.step * self.dt_ns))
        self._outputs(outputs)

    def restart_robot(self) -> None:
        """The robot process dies and a new one comes up, knowing no running skill."""
        self._do(self.execution.on_robot(False))
        fresh = SymbolicRobot(self.problem, self.durations, self.failures)
        fresh.resume(RobotMemory(step=self.robot.step, calls=dict(self.robot.calls)))
        fresh.world_changed(self.kb.state)
        self.robot = fresh
        self._do(self.execution.on_robot(True))

    def _do(self, commands: list[Command]) -> None:
        queue = list(commands)
        while queue:
            match queue.pop(0):
                case Emit(event=event):
                    self.events.append(event)
                case RequestPlan(revision=revision):
                    planned, _ = self.planner.plan(self.kb.state, self.goal)
                    reply = PlanReply(
                        outcome=planned.outcome,
                        revision=revision,
                        steps=planned.steps,
                        reason=planned.reason,
                        plan_id=f"p{revision}",
                    )
                    queue.extend(self.execution.on_plan(reply))
                case CancelSkill(skill_id=skill_id):
                    self.cancels.append(skill_id)
                    running = self.robot.running
                    if running is not None and running.call.skill_id == skill_id:
                        self._outputs([self.robot.cancel(skill_id)])
                case CallSkill(skill_id=skill_id, step=step):
                    call = SkillCall(skill_id=skill_id, action=step.action, args=step.args)
                    self.calls.append(call)
                    self.robot.call(call)
                    self._outputs(self.robot.started())

    def _outputs(self, outputs: list) -> None:  # type: ignore[type-arg]
        for output in outputs:
            match output:
                case WorldChange(add=add):
                    self._change(self.kb.apply(add), expected=False)
                case SkillUpdate():
                    if output.status.value == "started":
                        self.kb.skill_started(output.skill_id, output.action, output.args)
                    elif output.add or output.remove:
                        change = self.kb.apply(output.add, output.remove)
                        self._change(change, expected=True)
                    if output.status.value in ("succeeded", "failed"):
                        self.kb.skill_ended(output.skill_id)
                    event = SkillEvent(
                        skill_id=output.skill_id,
                        status=output.status,
                        step=self.robot.step,
                        reason=output.reason,
                        action=output.action,
                        args=output.args,
                    )
                    self._do(self.execution.on_skill_event(event))

    def _change(self, change: object, expected: bool) -> None:
        if change is not None:
            self.robot.world_changed(self.kb.state)
            self._do(self.execution.on_world(self.kb.state, self.kb.revision, expected))

    def kinds(self) -> list[str]:
        return [type(e).__name__ for e in self.events]
