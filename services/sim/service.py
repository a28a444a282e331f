"""The simulation on the bus: the robot server's skill contract for the SAPIEN robot,
plus what only a simulation has - camera frames, ground truth, and its inputs.

Per tick (one physics step, run on the bus dispatcher like every handler):
1. the robot server's tick: the engine steps, the clock goes out (every `clock_every`
   steps), skill events and kb updates through the server's outbox (services/world/
   robot_server.py: effects reach the kb before the event, retried until the deadline);
2. at each camera frame step of the scene (every 1 / (rate_hz * dt) steps): `sim/truth`,
   the frame transforms for viewers (`sim/tf`; `sim/scene` at the first frame and when
   objects come or go, services/sim/scene3d.py), then the due cameras' JPEG `CompressedImage` and `CameraInfo` on
   `sim/camera/<name>/image|info`. Rendering runs in the tick, so it holds the physics
   loop for one frame at most; the clock loop then catches up (`run_clock`).

Every input the engine takes (a call, a cancel, a disturbance, with its step and order)
is journalled in the run folder and published on `sim/input` before the reply to it
leaves, so a recording holds what re-simulation needs, and a restart resumes from it.
"""

from __future__ import annotations

import logging

import msgspec

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CompressedImage, Time
from schemas.scene3d import SIM_SCENE, SIM_TF
from schemas.sim import SIM_INPUT, SIM_TRUTH, SimInput
from services.runtime.bus import Bus
from services.sim.camera import CameraRig
from services.sim.robot import SimRobot
from services.sim.scene3d import SceneKeeper, transforms
from services.sim.truth import truth, truth_due
from services.world.robot_journal import InputTaken, RobotJournal
from services.world.robot_server import DEFAULT_EFFECTS_PATIENCE_S, RobotServer

log = logging.getLogger("refplan.sim")

CLOCK_PERIOD_S = 0.05  # sim time between published clock ticks


class SimService:
    def __init__(
        self,
        bus: Bus,
        robot: SimRobot,
        *,
        rig: CameraRig | None,
        journal: RobotJournal | None = None,
        effects_patience_s: float = DEFAULT_EFFECTS_PATIENCE_S,
    ) -> None:
        self.bus = bus
        self.robot = robot
        self.rig = rig
        self.journal = journal
        world = robot.sim.world
        self.server = RobotServer(
            bus,
            robot,
            dt_ns=world.dt_ns,
            journal=journal,
            effects_patience_s=effects_patience_s,
            clock_every=max(1, round(CLOCK_PERIOD_S / world.dt_s)),
        )
        robot.on_input = self.on_input
        self.frames = 0
        self.scene = SceneKeeper()

    def start(self) -> None:
        self.server.start()
        self.robot.hand_out()  # those taken before the bus opened: the script, a resume
        if self.server.world.fetch():
            self.robot.world_changed(self.server.world.state)

    def on_input(self, taken: SimInput) -> None:
        if self.journal is not None:
            self.journal.append(InputTaken(input=taken))
        self.bus.publish(SIM_INPUT, taken)

    def tick(self) -> None:
        self.server.tick()
        sim = self.robot.sim
        world = sim.world
        if not truth_due(world.scene, world.step):
            return
        grip = sim.hand.grip
        self.bus.publish(SIM_TRUTH, truth(world, held="" if grip is None else grip.name))
        if (update := self.scene.update(world)) is not None:
            self.bus.publish(SIM_SCENE, update)
        self.bus.publish(SIM_TF, transforms(world))
        if self.rig is None or not self.rig.due(world.step):
            return
        for frame in self.rig.render():
            stamp = Time.from_ns(frame.stamp_ns)
            image = CompressedImage(
                stamp_ns=frame.stamp_ns,
                timestamp=stamp,
                frame_id=frame.info.frame_id,
                data=frame.jpeg,
                format="jpeg",
                step=frame.step,
            )
            self.bus.publish(CAMERA_IMAGE, image, frame.camera)
            info = msgspec.structs.replace(frame.info, stamp_ns=frame.stamp_ns)
            self.bus.publish(CAMERA_INFO, info, frame.camera)
            self.frames += 1
