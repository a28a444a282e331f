"""The robot server: the bus adapter of a robot behind the skill interface
(services/world/robot.py), the symbolic one and the SAPIEN simulation alike.

Its clock loop (`run_clock`) hands each step to the bus dispatcher, so steps, skill
calls, disturbances and kb deltas are handled one at a time, in arrival order.

Rules:
- The robot's outputs leave in order through an outbox: a kb update (a disturbance's
  change, a skill's effects) is sent in the background and acknowledged before anything
  after it, so a skill's effects reach the kb before its SUCCEEDED event is published,
  while the clock keeps running. A disturbance with no facts (the cameras will tell the
  kb, services/sim/robot.py) sends nothing and is consumed at once.
- A kb that does not answer (restarting, paused) is asked again until it does or, for a
  skill's effects, until the skill's deadline (the call's `deadline_ns`, else
  `effects_patience_ns` after the skill ended) has passed in sim time: then the skill
  ends FAILED saying so. A kb that refuses a skill's effects fails the skill too.
- While effects are on their way the robot is busy: a new call is refused.
- With a journal (the run's folder) the clock, the consumed disturbances and the call
  counts survive a restart; sim time never goes backwards.
- The clock is published every `clock_every` steps (every step by default; a fast
  physics loop publishes every few, so sim time goes out at a readable rate).
"""

from __future__ import annotations

import argparse
import collections
import logging
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from schemas.clock import CLOCK, Clock
from schemas.disturb import SIM_DISTURB, Disturbance, DisturbanceAccepted
from schemas.errors import ErrorCode
from schemas.skills import (
    SIM_SKILL,
    SIM_SKILL_CANCEL,
    SIM_SKILL_EVENTS,
    SkillAccepted,
    SkillCall,
    SkillCancel,
    SkillCancelled,
    SkillEvent,
    SkillStatus,
)
from schemas.world import KB_DELTA, KB_UPDATE, DeltaCause, StateUpdate, WorldDelta
from services.runtime.bus import Bus, RequestError, ServiceError
from services.runtime.inflight import Inflight, request_in_background
from services.world.facts import to_wire
from services.world.mirror import WorldMirror
from services.world.robot import Output, Robot, SkillRefused, SkillUpdate, WorldChange
from services.world.robot_journal import (
    DisturbanceArmed,
    DisturbanceFired,
    RobotJournal,
    SkillCalled,
)

log = logging.getLogger("refplan.robot")

KB_UPDATE_TIMEOUT_S = 5.0
DEFAULT_EFFECTS_PATIENCE_S = 30.0


@dataclass
class _Outgoing:
    """An output on its way: its kb update (None once acknowledged), then its event."""

    output: Output
    update: StateUpdate | None
    deadline_ns: int = 0  # for a skill's effects: give up on the kb after this sim time


class RobotServer:
    def __init__(
        self,
        bus: Bus,
        robot: Robot,
        *,
        dt_ns: int,
        journal: RobotJournal | None = None,
        effects_patience_s: float = DEFAULT_EFFECTS_PATIENCE_S,
        clock_every: int = 1,
    ) -> None:
        self.bus = bus
        self.clock_every = clock_every
        self.robot = robot
        self.dt_ns = dt_ns
        self.journal = journal
        self.effects_patience_ns = round(effects_patience_s * 1e9)
        self.world = WorldMirror(bus, robot.problem.init)
        self.outbox: collections.deque[_Outgoing] = collections.deque()
        self.sending: Inflight | None = None
        self.deadlines: dict[str, int] = {}  # skill id -> the call's deadline_ns

    def start(self) -> None:
        self.bus.subscribe(KB_DELTA, self.on_delta)
        self.bus.serve(SIM_SKILL, self.on_call)
        self.bus.serve(SIM_DISTURB, self.on_disturb)
        self.bus.serve(SIM_SKILL_CANCEL, self.on_cancel)

    @property
    def stamp_ns(self) -> int:
        return self.robot.step * self.dt_ns

    # -- inputs --------------------------------------------------------------------------
    def on_delta(self, delta: WorldDelta, _key: str) -> None:
        if self.world.apply(delta):
            self.robot.world_changed(self.world.state)

    def on_call(self, call: SkillCall, _key: str) -> SkillAccepted:
        finishing = next(
            (o.output for o in self.outbox if isinstance(o.output, SkillUpdate) and o.update),
            None,
        )
        if finishing is not None:
            raise ServiceError(
                ErrorCode.CONFLICT,
                f"busy delivering the effects of skill {finishing.skill_id!r} to the kb",
            )
        try:
            step = self.robot.call(call)
        except SkillRefused as refused:
            code = ErrorCode.CONFLICT if refused.busy else ErrorCode.INVALID
            raise ServiceError(code, refused.detail) from None
        if self.journal is not None:
            self.journal.append(SkillCalled(skill_id=call.skill_id, action=call.action, step=step))
        if call.deadline_ns:
            self.deadlines[call.skill_id] = call.deadline_ns
        self._emit(self.robot.started())
        return SkillAccepted(stamp_ns=self.stamp_ns, skill_id=call.skill_id, step=step)

    def on_cancel(self, cancel: SkillCancel, _key: str) -> SkillCancelled:
        try:
            stopped = self.robot.cancel(cancel.skill_id)
        except SkillRefused as refused:
            raise ServiceError(ErrorCode.NOT_FOUND, refused.detail) from None
        self._emit([stopped])
        return SkillCancelled(
            stamp_ns=self.stamp_ns, skill_id=cancel.skill_id, step=self.robot.step
        )

    def on_disturb(self, disturbance: Disturbance, _key: str) -> DisturbanceAccepted:
        try:
            self.robot.disturb(disturbance)
        except SkillRefused as refused:
            raise ServiceError(ErrorCode.INVALID, refused.detail) from None
        if self.journal is not None:
            self.journal.append(DisturbanceArmed(disturbance=disturbance))
        return DisturbanceAccepted(
            stamp_ns=self.stamp_ns, disturbance_id=disturbance.disturbance_id
        )

    def tick(self) -> None:
        """One step of the robot's clock (runs on the dispatcher)."""
        outputs = self.robot.advance()
        if self.journal is not None:
            self.journal.lease(self.robot.step)
        if self.robot.step % self.clock_every == 0:
            self.bus.publish(
                CLOCK, Clock(stamp_ns=self.stamp_ns, step=self.robot.step, dt_ns=self.dt_ns)
            )
        self._check_effects_deadline()
        self._emit(outputs)

    # -- the outbox ----------------------------------------------------------------------
    def _emit(self, outputs: list[Output]) -> None:
        for output in outputs:
            self.outbox.append(self._outgoing(output))
        self._pump()

    def _outgoing(self, output: Output) -> _Outgoing:
        match output:
            case WorldChange(disturbance_id=name, add=add, remove=remove) if not (add or remove):
                log.info("disturbance %s at step %d: left to the cameras", name, self.robot.step)
                self._fired(name)
                return _Outgoing(output, None)
            case WorldChange(disturbance_id=name, add=add, remove=remove):
                log.info(
                    "disturbance %s at step %d: %s",
                    name,
                    self.robot.step,
                    " ".join([*map(str, sorted(add)), *(f"not {f}" for f in sorted(remove))]),
                )
                update = StateUpdate(
                    stamp_ns=self.stamp_ns,
                    add=to_wire(add),
                    remove=to_wire(remove),
                    cause=DeltaCause.UPDATE,
                    source=f"disturbance {name}",
                )
                return _Outgoing(output, update)
            case SkillUpdate():
                if output.status is SkillStatus.STARTED:
                    return _Outgoing(output, None)
                deadline_ns = self.deadlines.pop(output.skill_id, 0)
                if not (output.add or output.remove):
                    return _Outgoing(output, None)
                update = StateUpdate(
                    stamp_ns=self.stamp_ns,
                    add=to_wire(output.add),
                    remove=to_wire(output.remove),
                    cause=DeltaCause.SKILL,
                    skill_id=output.skill_id,
                    source=self.bus.service or "robot",
                )
                patience_ends_ns = deadline_ns or self.stamp_ns + self.effects_patience_ns
                return _Outgoing(output, update, patience_ends_ns)

    def _pump(self) -> None:
        """Send the head's update, or publish heads whose update is done, in order."""
        while self.outbox and self.sending is None:
            head = self.outbox[0]
            if head.update is not None:
                self._send(head.update)
                return
            self.outbox.popleft()
            if isinstance(head.output, SkillUpdate):
                self._publish_event(head.output)

    def _send(self, update: StateUpdate) -> None:
        # Retried until the kb answers: a skill's effects are given up on only at its
        # deadline, in sim time (see `_check_effects_deadline`).
        self.sending = request_in_background(
            self.bus,
            KB_UPDATE,
            update,
            on_reply=self._on_update_reply,
            on_error=self._on_update_error,
            timeout_s=KB_UPDATE_TIMEOUT_S,
            patience_s=float("inf"),
        )

    def _on_update_reply(self, delta: WorldDelta) -> None:
        self.sending = None
        head = self.outbox[0]
        head.update = None
        if isinstance(head.output, WorldChange):
            # Consumed once the kb has it: a crash before this fires it again (a move to
            # the same place changes nothing), never loses it.
            self._fired(head.output.disturbance_id)
        if self.world.apply(delta):
            self.robot.world_changed(self.world.state)
        self._pump()

    def _on_update_error(self, error: RequestError) -> None:
        self.sending = None
        head = self.outbox[0]
        assert head.update is not None
        log.error("kb refused %s: %s", head.update.source, error.reply.detail)
        head.update = None
        if isinstance(head.output, SkillUpdate):
            head.output = _failed(head.output, f"the kb refused its effects: {error.reply.detail}")
        else:
            self.outbox.popleft()  # a disturbance the kb will not take did not happen
        self._pump()

    def _fired(self, disturbance_id: str) -> None:
        if self.journal is not None:
            self.journal.append(
                DisturbanceFired(disturbance_id=disturbance_id, step=self.robot.step)
            )

    def _check_effects_deadline(self) -> None:
        if self.sending is None or not self.outbox:
            return
        head = self.outbox[0]
        if not isinstance(head.output, SkillUpdate) or self.stamp_ns <= head.deadline_ns:
            return
        self.sending.abandon()
        self.sending, head.update = None, None
        seconds = head.deadline_ns / 1e9
        log.error(
            "skill %s: the kb did not take its effects by %g s", head.output.skill_id, seconds
        )
        head.output = _failed(
            head.output,
            f"the kb did not confirm its effects by the skill's deadline ({seconds:g} s of sim time)",
        )
        self._pump()

    def _publish_event(self, output: SkillUpdate) -> None:
        self.bus.publish(
            SIM_SKILL_EVENTS,
            SkillEvent(
                stamp_ns=self.stamp_ns,
                skill_id=output.skill_id,
                status=output.status,
                step=self.robot.step,
                reason=output.reason,
                action=output.action,
                args=output.args,
            ),
        )


def _failed(output: SkillUpdate, why: str) -> SkillUpdate:
    what = f"({' '.join((output.action, *output.args))})"
    return SkillUpdate(
        output.skill_id, output.action, output.args, SkillStatus.FAILED, reason=f"{what}: {why}"
    )


class Clocked(Protocol):
    """A server whose `tick` runs one step on its bus's dispatcher."""

    @property
    def bus(self) -> Bus: ...

    def tick(self) -> None: ...


def run_clock(
    server: Clocked, stop: threading.Event, period_s: float, *, catch_up_s: float = 0.0
) -> None:
    """Submit one tick per `period_s` of wall time until `stop`; the dispatcher runs them
    in order, and a tick is submitted only once the one before has run. A tick that
    took longer than its period is made up for by running the following ones back to
    back, for up to `catch_up_s` of lag (the simulation: a camera frame holds one tick
    for tens of milliseconds, and sim time should keep pace with wall time); by default
    none, so every tick gets at least its period (the symbolic robot: a skill lasts at
    least its steps' worth of wall time). `period_s` 0 runs as fast as ticks are handled."""
    done = threading.Event()

    def tick() -> None:
        server.tick()
        done.set()

    due = time.monotonic()
    while not stop.is_set():
        done.clear()
        server.bus.dispatcher.submit(tick)
        while not done.wait(0.5):  # the dispatcher may be busy with a long request
            if stop.is_set():
                return
        if period_s > 0:
            due = max(due + period_s, time.monotonic() - catch_up_s)
            stop.wait(max(0.0, due - time.monotonic()))


def add_robot_arguments(parser: argparse.ArgumentParser, journal: str) -> None:
    """The options every robot process takes: its disturbance script, its run folder
    (`journal`: what it journals there, in words) and the kb's patience for effects."""
    parser.add_argument(
        "--disturbances",
        type=Path,
        metavar="FILE",
        help="TOML script: [[disturbances]] with disturbance_id, change, when",
    )
    parser.add_argument("--run-dir", type=Path, help=f"the run's folder: {journal}")
    parser.add_argument(
        "--effects-patience-s",
        type=float,
        default=DEFAULT_EFFECTS_PATIENCE_S,
        help="sim seconds a skill's effects are offered to a kb that does not answer, "
        "for calls without a deadline (default: %(default)s)",
    )
