"""Ground truth of the simulated world at a step, as the wire's `SimTruth`, taken at
every camera frame step of the scene (whether or not the cameras render).

Taken right after a physics step, before the inputs of that step's boundary, so a
re-simulation that applies the same inputs at the same boundaries takes it at the same
moment. Values are the engine's float32 numbers widened to float64 (exact), so equal
worlds give equal bits in every encoding.
"""

from __future__ import annotations

import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.sim import ObjectPose, SimTruth
from services.sim.geometry import to_wire, yaw_quat
from services.sim.world import SimWorld
from services.world.scene import Scene


def truth(world: SimWorld, held: str = "") -> SimTruth:
    x, y, yaw = world.robot.base()
    return SimTruth(
        stamp_ns=world.stamp_ns,
        step=world.step,
        objects=tuple(
            ObjectPose(name=name, pose=to_wire(entity.pose))
            for name, entity in sorted(world.objects.items())
        ),
        base=to_wire(sapien.Pose([x, y, 0.0], yaw_quat(yaw))),
        tcp=to_wire(world.robot.tcp_pose()),
        joints=tuple(float(q) for q in world.robot.qpos()),
        held=held,
    )


def frame_period_steps(rate_hz: float, dt_s: float) -> int:
    """Physics steps between two frames of a camera rendering at `rate_hz` of sim time."""
    return max(1, round(1.0 / (rate_hz * dt_s)))


def truth_due(scene: Scene, step: int) -> bool:
    """Whether `step` is a frame step of one of the scene's cameras."""
    dt_s = scene.spec.physics.dt_s
    return any(step % frame_period_steps(c.rate_hz, dt_s) == 0 for c in scene.spec.cameras)
