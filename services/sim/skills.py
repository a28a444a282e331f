"""Skill controllers: state machines the physics loop steps once per physics step.

A controller is a list of phases run in order; each phase sets drive targets every step
and says when it is done. A phase that finds the world not as the skill needs it raises
`SkillFailed` with the physical reason, which ends the skill FAILED. Outcomes report what
the world shows, never what the plan expected:

- drive (approach, move): the base follows its route and must end within
  `DOCK_TOLERANCE_M` / `DOCK_TOLERANCE_RAD` of the goal pose;
- grasp: the arm reaches (lift, then reach) the pose the object had when the skill
  started (the robot's last look at it; the camera's estimate replaces this once
  perception closes the loop), the gripper closes, and the object is attached to the
  gripper by a 6-DoF drive only if it really is within `GRASP_DISTANCE_M` of the grasp
  point; otherwise the skill fails and says how far the object is;
- place (drop): the held object is set down on a free spot of the furniture's region,
  released, and must come to rest inside that region.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
import sapien  # type: ignore[import-untyped]  # ships no type information

from services.sim.fetch import ARM_REST, GRIPPER_OPEN_M, gripper_target
from services.sim.geometry import wrap_angle
from services.sim.motion import Waypoint, arm_trajectory, base_trajectory
from services.sim.placement import free_spot, reach_point
from services.sim.world import SimWorld, object_half_width_m, object_height_m
from services.world.scene import Pose2D

DOCK_TOLERANCE_M = 0.03
DOCK_TOLERANCE_RAD = 0.05
GRASP_DISTANCE_M = 0.03
BLOCKED_ERROR_M = 0.15  # base lagging its target by more: something is in the way
ARM_TOLERANCE_RAD = 0.02
SETTLE_STEPS = 300  # a drive gets this long to converge after its trajectory ends
REST_SPEED_M_S = 0.005
REST_STEPS = 20
PRE_GRASP_BACK_M = 0.15
LIFT_M = 0.08
CLEAR_M = 0.15
CARTESIAN_STEP_M = 0.05
MAX_JOINT_JUMP_RAD = 0.6  # between neighbouring line poses: more means another branch
ALREADY_THERE = 0.01  # position error (m) + 0.1 m/rad x orientation error
UP = np.array([0.0, 0.0, 1.0])
CARRY_TCP_IN_BASE = (0.6, 0.0, 0.95)  # where the held object travels, in the base frame


class SkillFailed(Exception):
    """The world is not as the skill needs it; the message is the physical reason."""


Phase = Iterator[None]  # a generator: one `yield` per physics step


@dataclass
class Grip:
    """The object held by the gripper, attached by a drive."""

    name: str
    drive: sapien.physx.PhysxDriveComponent
    tcp_from_object: sapien.Pose


@dataclass
class Hand:
    grip: Grip | None = None


@dataclass
class Controller:
    """Runs phases in order; `step` before each physics step returns None while running,
    then the outcome: "" for success or the failure's reason."""

    phases: list[Callable[[], Phase]]
    _current: Phase | None = None
    _index: int = 0
    steps: int = 0
    outcome: str | None = field(default=None, init=False)

    @property
    def progress(self) -> float:
        return self._index / max(1, len(self.phases))

    def step(self) -> str | None:
        if self.outcome is not None:
            return self.outcome
        self.steps += 1
        try:
            while True:
                if self._current is None:
                    if self._index == len(self.phases):
                        self.outcome = ""
                        return self.outcome
                    self._current = self.phases[self._index]()
                try:
                    next(self._current)
                    return None
                except StopIteration:
                    self._current = None
                    self._index += 1
        except SkillFailed as failure:
            self.outcome = str(failure) or "failed"
            return self.outcome


# -- phases ------------------------------------------------------------------------------
def drive(world: SimWorld, waypoints: list[Waypoint], goal: Pose2D, what: str) -> Phase:
    robot = world.robot
    x, y, yaw = robot.base()
    for target in base_trajectory(Pose2D(x_m=x, y_m=y, yaw_rad=yaw), waypoints, world.dt_s):
        robot.drive_base(target.x_m, target.y_m, target.yaw_rad)
        yield
        bx, by, _ = robot.base()
        if math.hypot(bx - target.x_m, by - target.y_m) > BLOCKED_ERROR_M:
            raise SkillFailed(f"the base is blocked at ({bx:.2f}, {by:.2f}) on its way to {what}")
    for _ in range(SETTLE_STEPS):  # settle well inside the tolerance
        distance, angle = _base_error(world, goal)
        if distance <= DOCK_TOLERANCE_M / 3 and angle <= DOCK_TOLERANCE_RAD / 3:
            return
        yield
    if not _docked(world, goal):
        distance, angle = _base_error(world, goal)
        raise SkillFailed(
            f"the base stopped {distance * 100:.1f} cm / {math.degrees(angle):.1f} deg from "
            f"{what} (tolerance {DOCK_TOLERANCE_M * 100:.0f} cm, "
            f"{math.degrees(DOCK_TOLERANCE_RAD):.0f} deg)"
        )


def require_docked(world: SimWorld, dock: Pose2D, furniture: str) -> Phase:
    if not _docked(world, dock):
        distance, _ = _base_error(world, dock)
        raise SkillFailed(
            f"{world.scene.spec.robot.name} is {distance:.2f} m from its docking pose at "
            f"{furniture}"
        )
    return
    yield


def move_arm(world: SimWorld, goal: np.ndarray, what: str) -> Phase:
    robot = world.robot
    for target in arm_trajectory(robot.arm(), goal, world.dt_s):
        robot.drive_arm(target)
        yield
    for _ in range(SETTLE_STEPS):
        if float(np.max(np.abs(robot.arm() - goal))) <= ARM_TOLERANCE_RAD:
            return
        yield
    error = float(np.max(np.abs(robot.arm() - goal)))
    raise SkillFailed(f"the arm did not reach {what} (joint error {error:.3f} rad)")


def reach(world: SimWorld, tcp_world: sapien.Pose, what: str, *, planar: bool = False) -> Phase:
    """Move the TCP to a pose: IK along the straight line from where it is, in steps of
    at most `CARTESIAN_STEP_M`, each seeded by the previous solution (so the arm stays on
    one IK branch and sweeps nothing), then through those joint poses. A direct IK
    solution if the line has none."""
    robot = world.robot
    if robot.pose_error(tcp_world) <= ALREADY_THERE:
        return  # a new IK solution could be another branch: do not swing the arm
    path = _line_solutions(world, tcp_world, planar)
    if path is None:
        solution = robot.solve_arm(tcp_world, [robot.arm(), np.asarray(ARM_REST)], planar=planar)
        if solution is None:
            p = tcp_world.p
            raise SkillFailed(
                f"no arm pose puts the gripper at {what} ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) "
                "from where the base stands"
            )
        path = [solution.qpos]
    for joints in path[:-1]:
        for target in arm_trajectory(robot.arm_target(), joints, world.dt_s):
            robot.drive_arm(target)
            yield
    yield from move_arm(world, path[-1], what)


def _line_solutions(world: SimWorld, goal: sapien.Pose, planar: bool) -> list[np.ndarray] | None:
    robot = world.robot
    start = robot.tcp_pose()
    distance = float(np.linalg.norm(np.asarray(goal.p) - np.asarray(start.p)))
    count = max(1, math.ceil(distance / CARTESIAN_STEP_M))
    seed = robot.arm()
    solutions = []
    for k in range(1, count + 1):
        s = k / count
        pose = sapien.Pose(
            list((1 - s) * np.asarray(start.p) + s * np.asarray(goal.p)), list(goal.q)
        )
        solution = robot.solve_arm(pose, [seed], planar=planar, seeds_only=True)
        if solution is None or _travel(solution.qpos, seed) > MAX_JOINT_JUMP_RAD:
            return None
        seed = solution.qpos
        solutions.append(seed)
    return solutions


def _travel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)))


def gripper(world: SimWorld, opening_m: float, steps: int = 40) -> Phase:
    world.robot.drive_gripper(opening_m)
    for _ in range(steps):
        yield


def close_and_attach(
    world: SimWorld, hand: Hand, obj: str, retreat: list[tuple[sapien.Pose, str]]
) -> Phase:
    """Close on the object; attach it only if it is within reach of the grasp point,
    else open, retreat through `retreat` and fold the arm."""
    scene_obj = world.scene.object(obj)
    yield from gripper(world, max(0.0, object_half_width_m(scene_obj) - 0.004))
    pose = world.object_pose(obj)
    if pose is None:
        raise SkillFailed(
            f"no object within {GRASP_DISTANCE_M * 100:.0f} cm of the gripper ({obj} is gone)"
        )
    tcp = world.robot.tcp_pose()
    distance = _distance_to_axis(tcp.p, pose.p, object_height_m(scene_obj))
    if distance > GRASP_DISTANCE_M:
        # Back off the way the arm came before saying so, so nothing is swept away.
        yield from gripper(world, GRIPPER_OPEN_M, steps=20)
        for pose, what in retreat:
            yield from reach(world, pose, what)
        yield from move_arm(world, np.asarray(ARM_REST), "the rest pose")
        raise SkillFailed(
            f"no object within {GRASP_DISTANCE_M * 100:.0f} cm of the gripper "
            f"({obj} is {distance:.2f} m away)"
        )
    tcp_from_object = tcp.inv() * pose
    drive = world.sapien_scene.create_drive(
        world.robot.tcp, tcp_from_object, world.body(obj), sapien.Pose()
    )
    for axis in ("x", "y", "z"):
        getattr(drive, f"set_drive_property_{axis}")(1e5, 1e3, 1e4)
    drive.set_drive_property_twist(1e4, 1e2, 1e3)
    drive.set_drive_property_swing(1e4, 1e2, 1e3)
    hand.grip = Grip(obj, drive, tcp_from_object)


def release(world: SimWorld, hand: Hand) -> Phase:
    grip = hand.grip
    if grip is not None:
        detach(grip)
        hand.grip = None
    yield from gripper(world, GRIPPER_OPEN_M, steps=30)


def detach(grip: Grip) -> None:
    """Remove the drive that holds the object (it then falls, or stays where put)."""
    entity = grip.drive.entity
    if entity is not None:
        entity.remove_component(grip.drive)


def require_held(world: SimWorld, hand: Hand, obj: str) -> Phase:
    pose = world.object_pose(obj)
    if hand.grip is None or hand.grip.name != obj or pose is None:
        raise SkillFailed(f"{world.scene.spec.robot.name} does not hold {obj}")
    expected = world.robot.tcp_pose() * hand.grip.tcp_from_object
    distance = float(np.linalg.norm(np.asarray(expected.p) - np.asarray(pose.p)))
    if distance > GRASP_DISTANCE_M:
        raise SkillFailed(f"{obj} slipped out of the gripper")
    return
    yield


def come_to_rest(world: SimWorld, obj: str, furniture: str) -> Phase:
    body = world.body(obj)
    still = 0
    for _ in range(SETTLE_STEPS):
        speed = float(np.linalg.norm(body.get_linear_velocity()))
        still = still + 1 if speed < REST_SPEED_M_S else 0
        if still >= REST_STEPS:
            break
        yield
    pose = world.object_pose(obj)
    assert pose is not None
    region = world.scene.region(furniture)
    inside = all(
        lo <= p <= hi for p, lo, hi in zip(pose.p, region.min_m, region.max_m, strict=True)
    )
    if still < REST_STEPS or not inside:
        x, y, z = (float(v) for v in pose.p)
        state = "rests" if still >= REST_STEPS else "is still moving"
        raise SkillFailed(f"{obj} {state} at ({x:.2f}, {y:.2f}, {z:.2f}), not on {furniture}")


# -- skills ------------------------------------------------------------------------------
def drive_skill(
    world: SimWorld, hand: Hand, waypoints: list[Waypoint], goal: Pose2D, what: str
) -> Controller:
    """Fold the arm (rest, or the carry pose when holding something), then drive."""
    stow = (
        (lambda: reach(world, _carry_pose(world), "the carry pose", planar=True))
        if hand.grip is not None
        else (lambda: move_arm(world, np.asarray(ARM_REST), "the rest pose"))
    )
    return Controller([stow, lambda: drive(world, waypoints, goal, what)])


def grasp_skill(world: SimWorld, hand: Hand, obj: str, furniture: str) -> Controller:
    """Grasp `obj` where it is now (this call's look at it) from `furniture`'s dock."""
    dock = world.scene.furniture(furniture).dock
    if hand.grip is not None:
        raise SkillFailed(f"the gripper already holds {hand.grip.name}")
    seen = world.object_pose(obj)
    if seen is None:
        raise SkillFailed(f"{obj} is not in the world")
    region = world.scene.region(furniture)
    if not all(lo <= p <= hi for p, lo, hi in zip(seen.p, region.min_m, region.max_m, strict=True)):
        raise SkillFailed(f"{obj} is not on {furniture}")
    yaw = dock.yaw_rad
    at = np.asarray(seen.p, dtype=np.float64)
    back = np.array([math.cos(yaw), math.sin(yaw), 0.0]) * -PRE_GRASP_BACK_M
    pre = gripper_target(tuple(at + back + LIFT_M * UP), yaw)
    approach = gripper_target(tuple(at + back), yaw)
    grasp = gripper_target(tuple(at), yaw)
    lifted = gripper_target(tuple(at + LIFT_M * UP), yaw)
    return Controller(
        [
            lambda: require_docked(world, dock, furniture),
            lambda: gripper(world, GRIPPER_OPEN_M, steps=1),
            lambda: reach(world, pre, f"above and before {obj}"),
            lambda: reach(world, approach, f"before {obj}"),
            lambda: reach(world, grasp, obj),
            lambda: close_and_attach(
                world, hand, obj, [(approach, f"before {obj}"), (pre, f"above and before {obj}")]
            ),
            lambda: reach(world, lifted, f"{obj} lifted"),
            lambda: reach(world, _carry_pose(world), "the carry pose", planar=True),
            lambda: require_held(world, hand, obj),
        ]
    )


def place_skill(world: SimWorld, hand: Hand, obj: str, furniture: str) -> Controller:
    """Set the held `obj` down on a free spot of `furniture`'s region and let go."""
    dock = world.scene.furniture(furniture).dock
    if hand.grip is None or hand.grip.name != obj:
        raise SkillFailed(f"{world.scene.spec.robot.name} does not hold {obj}")
    scene_obj = world.scene.object(obj)
    others = [p for name, e in world.objects.items() if name != obj for p in [e.pose.p]]
    spot = free_spot(world.scene, furniture, scene_obj, others, reach_point(dock))
    if spot is None:
        raise SkillFailed(f"no free spot on {furniture} for {obj}")
    yaw = dock.yaw_rad
    lift = np.array([0.0, 0.0, object_height_m(scene_obj) / 2 + 0.01])
    center = np.asarray(spot) + lift
    offset = np.asarray(hand.grip.tcp_from_object.p)
    tcp_at = (
        center
        - np.asarray(gripper_target((0, 0, 0), yaw).to_transformation_matrix()[:3, :3]) @ offset
    )
    back = np.array([math.cos(yaw), math.sin(yaw), 0.0]) * -PRE_GRASP_BACK_M
    pre = gripper_target(tuple(tcp_at + back + LIFT_M * UP), yaw)
    above = gripper_target(tuple(tcp_at + LIFT_M * UP), yaw)
    down = gripper_target(tuple(tcp_at), yaw)
    retreat = gripper_target(tuple(tcp_at + back), yaw)
    clear = gripper_target(tuple(tcp_at + back + CLEAR_M * UP), yaw)
    return Controller(
        [
            lambda: require_docked(world, dock, furniture),
            lambda: require_held(world, hand, obj),
            lambda: reach(world, pre, f"above and before {furniture}"),
            lambda: reach(world, above, f"above the spot on {furniture}"),
            lambda: reach(world, down, f"the spot on {furniture}"),
            lambda: release(world, hand),
            lambda: reach(world, retreat, f"back from {furniture}"),
            # Up before folding: a joint-space path to the rest pose sweeps low.
            lambda: reach(world, clear, f"above {furniture}"),
            lambda: move_arm(world, np.asarray(ARM_REST), "the rest pose"),
            lambda: come_to_rest(world, obj, furniture),
        ]
    )


def _carry_pose(world: SimWorld) -> sapien.Pose:
    x, y, yaw = world.robot.base()
    cx, cy, cz = CARRY_TCP_IN_BASE
    return gripper_target(
        (
            x + cx * math.cos(yaw) - cy * math.sin(yaw),
            y + cx * math.sin(yaw) + cy * math.cos(yaw),
            cz,
        ),
        yaw,
    )


def _docked(world: SimWorld, goal: Pose2D) -> bool:
    distance, angle = _base_error(world, goal)
    return distance <= DOCK_TOLERANCE_M and angle <= DOCK_TOLERANCE_RAD


def _base_error(world: SimWorld, goal: Pose2D) -> tuple[float, float]:
    x, y, yaw = world.robot.base()
    return math.hypot(x - goal.x_m, y - goal.y_m), abs(wrap_angle(yaw - goal.yaw_rad))


def _distance_to_axis(tcp: np.ndarray, center: np.ndarray, height_m: float) -> float:
    """Distance from the grasp point to the object's vertical axis segment."""
    dz = max(0.0, abs(float(tcp[2] - center[2])) - height_m / 2)
    return math.hypot(math.hypot(float(tcp[0] - center[0]), float(tcp[1] - center[1])), dz)
