"""The symbolic skill server: the bus adapter of `SymbolicRobot`.

Its main loop advances the robot one step every `dt_s` of wall time (or as fast as the
bus allows with `--fast`); each step is handed to the bus dispatcher, so steps, skill
calls, disturbances and kb deltas are handled one at a time, in arrival order. A skill's
effects are sent to the kb (and acknowledged) before its SUCCEEDED event is published.
"""

from __future__ import annotations

import logging
import threading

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
)
from schemas.world import KB_DELTA, KB_UPDATE, DeltaCause, StateUpdate, WorldDelta
from services.runtime.bus import Bus, RequestError, ServiceError
from services.skills.symbolic import Output, SkillRefused, SkillUpdate, SymbolicRobot, WorldChange
from services.world.facts import to_wire
from services.world.mirror import WorldMirror

log = logging.getLogger("refplan.skills")


class SkillServer:
    def __init__(self, bus: Bus, robot: SymbolicRobot, *, dt_ns: int) -> None:
        self.bus = bus
        self.robot = robot
        self.dt_ns = dt_ns
        self.world = WorldMirror(bus, robot.problem.init)

    def start(self) -> None:
        self.bus.subscribe(KB_DELTA, self.on_delta)
        self.bus.serve(SIM_SKILL, self.on_call)
        self.bus.serve(SIM_DISTURB, self.on_disturb)
        self.bus.serve(SIM_SKILL_CANCEL, self.on_cancel)

    @property
    def stamp_ns(self) -> int:
        return self.robot.step * self.dt_ns

    def on_delta(self, delta: WorldDelta, _key: str) -> None:
        if self.world.apply(delta):
            self.robot.world_changed(self.world.state)

    def on_call(self, call: SkillCall, _key: str) -> SkillAccepted:
        try:
            step = self.robot.call(call)
        except SkillRefused as refused:
            code = ErrorCode.CONFLICT if refused.busy else ErrorCode.INVALID
            raise ServiceError(code, refused.detail) from None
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
        return DisturbanceAccepted(
            stamp_ns=self.stamp_ns, disturbance_id=disturbance.disturbance_id
        )

    def tick(self) -> None:
        """One step of the robot's clock (runs on the dispatcher)."""
        outputs = self.robot.advance()
        self.bus.publish(
            CLOCK, Clock(stamp_ns=self.stamp_ns, step=self.robot.step, dt_ns=self.dt_ns)
        )
        self._emit(outputs)

    def _emit(self, outputs: list[Output]) -> None:
        for output in outputs:
            match output:
                case WorldChange(disturbance_id=name, add=add):
                    log.info(
                        "disturbance %s at step %d: %s",
                        name,
                        self.robot.step,
                        " ".join(map(str, sorted(add))),
                    )
                    self._update(
                        StateUpdate(
                            stamp_ns=self.stamp_ns,
                            add=to_wire(add),
                            cause=DeltaCause.UPDATE,
                            source=f"disturbance {name}",
                        )
                    )
                case SkillUpdate():
                    if output.add or output.remove:
                        self._update(
                            StateUpdate(
                                stamp_ns=self.stamp_ns,
                                add=to_wire(output.add),
                                remove=to_wire(output.remove),
                                cause=DeltaCause.SKILL,
                                skill_id=output.skill_id,
                                source="skills",
                            )
                        )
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

    def _update(self, update: StateUpdate) -> None:
        try:  # the robot's effects must reach the kb, also across a kb restart
            delta = self.bus.request_until_served(KB_UPDATE, update, timeout_s=5.0, patience_s=60.0)
        except RequestError as error:
            log.error("kb refused %s: %s", update.source, error.reply.detail)
            return
        if self.world.apply(delta):
            self.robot.world_changed(self.world.state)


def run_clock(server: SkillServer, stop: threading.Event, dt_s: float) -> None:
    """Submit one tick per period until `stop`; the dispatcher runs them in order."""
    done = threading.Event()
    done.set()

    def tick() -> None:
        server.tick()
        done.set()

    while not stop.is_set():
        if done.is_set():  # never queue ticks faster than they are handled
            done.clear()
            server.bus.dispatcher.submit(tick)
        stop.wait(dt_s)
