"""A symbolic robot: runs skills by the domain's action model, step by step.

It stands in for the simulation behind the same skill interface (services/world/robot.py), so the closed loop can
be run and tested without SAPIEN. It owns the clock: time is a step counter, and every
input (a skill call, a disturbance) takes effect at a step boundary.

Rules:
- One skill at a time; a call while another runs is refused as busy.
- A call is accepted only if the action's precondition holds now; the skill then takes
  `duration_steps` and, at its end, succeeds only if the precondition *still* holds (the
  cup may have been taken meanwhile) and no injected failure applies; on success its
  effects (computed from the state at that moment) go to the kb.
- A disturbance moves an object (sets its placement fluent) at a given step, or when a
  skill of a given action (and arguments) reaches a given status.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from schemas.disturb import AtStep, Disturbance, MoveObject
from schemas.skills import SkillCall, SkillStatus
from services.pddl import Fact, PddlError, Problem, State
from services.pddl.semantics import effects, is_applicable
from services.world.disturbance_script import fired_on
from services.world.robot import Output, SkillRefused, SkillUpdate, WorldChange
from services.world.robot_journal import RobotMemory

__all__ = ["Output", "SkillRefused", "SkillUpdate", "SymbolicRobot", "WorldChange"]


@dataclass
class _Running:
    call: SkillCall
    end_step: int


@dataclass
class SymbolicRobot:
    problem: Problem
    duration_steps: dict[str, int]  # per action; "*" for the rest
    failures: dict[str, set[int]] = field(default_factory=dict)  # action -> failing call numbers
    place_fluent: str = "position"
    state: State = field(init=False)
    step: int = 0
    running: _Running | None = None
    calls: dict[str, int] = field(default_factory=dict)  # per action, how many so far
    pending: list[Disturbance] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.state = self.problem.init

    # -- inputs --------------------------------------------------------------------------
    def call(self, call: SkillCall) -> int:
        """Accept `call` (return the step it starts at) or raise SkillRefused."""
        if self.running is not None:
            raise SkillRefused(
                f"busy with skill {self.running.call.skill_id!r} ({self.running.call.action})",
                busy=True,
            )
        action = self.problem.domain.actions.get(call.action)
        if action is None:
            raise SkillRefused(f"no skill for action {call.action!r}")
        try:
            applicable = is_applicable(action, call.args, self.state, self.problem)
        except PddlError as error:
            raise SkillRefused(str(error)) from None
        if not applicable:
            raise SkillRefused(
                f"({call.action} {' '.join(call.args)}) cannot start: its "
                "precondition does not hold"
            )
        duration = self.duration_steps.get(call.action, self.duration_steps.get("*", 1))
        self.running = _Running(call, self.step + max(1, duration))
        self.calls[call.action] = self.calls.get(call.action, 0) + 1
        return self.step

    def cancel(self, skill_id: str) -> SkillUpdate:
        """Stop the running skill `skill_id` now, without effects; raise SkillRefused if
        it is not the one running."""
        running = self.running
        if running is None or running.call.skill_id != skill_id:
            raise SkillRefused(f"skill {skill_id!r} is not running")
        self.running = None
        call = running.call
        return SkillUpdate(
            call.skill_id, call.action, tuple(call.args), SkillStatus.FAILED, reason="cancelled"
        )

    def disturb(self, disturbance: Disturbance) -> None:
        match disturbance.change:
            case MoveObject(object=obj, to=place) if place:
                known = self.problem.all_objects()
                for name in (obj, place):
                    if name not in known:
                        raise SkillRefused(
                            f"disturbance {disturbance.disturbance_id!r}: unknown object {name!r}"
                        )
            case _:
                raise SkillRefused(
                    f"disturbance {disturbance.disturbance_id!r}: the symbolic "
                    "world can only move an object to a named place"
                )
        self.pending.append(disturbance)

    def world_changed(self, state: State) -> None:
        self.state = state

    def resume(self, memory: RobotMemory) -> None:
        """Take up what a predecessor journalled: its clock, its call counts, the
        disturbances it armed; whatever it fired stays consumed (the script's included).
        Its running skill is not taken up."""
        self.step = max(self.step, memory.step)
        for action, count in memory.calls.items():
            self.calls[action] = self.calls.get(action, 0) + count
        self.pending = [d for d in self.pending if d.disturbance_id not in memory.fired]
        for disturbance in memory.armed:
            if disturbance.disturbance_id not in memory.fired:
                self.disturb(disturbance)

    # -- time ----------------------------------------------------------------------------
    def started(self) -> list[Output]:
        """Outputs of a call just accepted (its STARTED event and triggered disturbances)."""
        assert self.running is not None
        call = self.running.call
        event = SkillUpdate(call.skill_id, call.action, tuple(call.args), SkillStatus.STARTED)
        return [event, *self._triggered(call, SkillStatus.STARTED)]

    def advance(self) -> list[Output]:
        """One step: due disturbances, then the end of the running skill if it is due."""
        self.step += 1
        outputs: list[Output] = []
        for disturbance in [
            d for d in self.pending if isinstance(d.when, AtStep) and d.when.step <= self.step
        ] + [d for d in self.pending if d.when is None]:
            outputs.append(self._apply(disturbance))
        running = self.running
        if running is not None and self.step >= running.end_step:
            self.running = None
            outcome = self._finish(running.call)
            outputs += [outcome, *self._triggered(running.call, outcome.status)]
        return outputs

    def _finish(self, call: SkillCall) -> SkillUpdate:
        action = self.problem.domain.actions[call.action]
        args = tuple(call.args)
        if self.calls[call.action] in self.failures.get(call.action, set()):
            return SkillUpdate(
                call.skill_id,
                call.action,
                args,
                SkillStatus.FAILED,
                reason=f"injected failure of {call.action} call #{self.calls[call.action]}",
            )
        if not is_applicable(action, args, self.state, self.problem):
            return SkillUpdate(
                call.skill_id,
                call.action,
                args,
                SkillStatus.FAILED,
                reason=f"({call.action} {' '.join(args)}): the world changed "
                "during the skill; its precondition no longer holds",
            )
        adds, deletes = effects(action, args, self.state, self.problem)
        return SkillUpdate(
            call.skill_id, call.action, args, SkillStatus.SUCCEEDED, add=adds, remove=deletes
        )

    def _triggered(self, call: SkillCall, status: SkillStatus) -> list[Output]:
        fired = fired_on(self.pending, call.action, tuple(call.args), status)
        return [self._apply(d) for d in fired]

    def _apply(self, disturbance: Disturbance) -> WorldChange:
        self.pending.remove(disturbance)
        change = disturbance.change
        assert isinstance(change, MoveObject)
        return WorldChange(
            disturbance.disturbance_id,
            frozenset({Fact(self.place_fluent, (change.object, change.to))}),
        )
