"""The Fetch mobile manipulator in a SAPIEN scene: joint drives, gripper, arm IK.

The base is three virtual joints (x, y, yaw) on a root fixed at the world origin, so
`base` coordinates are world coordinates. Pitfalls handled here (see NOTES.md): base
and wheel shapes must not touch the ground or the base cannot move (they share a
collision-group bit with the ground, which disables those pairs); robot links ignore
gravity, so the joint drives hold a pose exactly instead of sagging (the held object
still weighs on the gripper); the pinocchio IK ignores joint limits, so a solution is
clipped to them and re-checked, from several seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sapien  # type: ignore[import-untyped]  # ships no type information

from services.sim.assets import fetch_urdf
from services.sim.geometry import wrap_angle, yaw_quat

NO_GROUND_CONTACT_BIT = 1 << 30  # in collision group 2: pairs sharing it do not collide
BASE_JOINTS = ("root_x_axis_joint", "root_y_axis_joint", "root_z_rotation_joint")
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "upperarm_roll_joint",
    "elbow_flex_joint",
    "forearm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)
GRIPPER_JOINTS = ("l_gripper_finger_joint", "r_gripper_finger_joint")
PLANAR_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_flex_joint",
    "wrist_flex_joint",
)
TCP_LINK = "gripper_link"  # its origin lies between the finger pads
GRIPPER_OPEN_M = 0.05  # per finger: the joint's upper limit
TORSO_UP_M = 0.386
# ManiSkill's "rest" keyframe of the arm: folded above the base, clear of the doorway.
ARM_REST = (-0.370, -1.032, 0.695, 0.955, -0.1, 2.077, 0.0)
# Drive gains (stiffness, damping, force limit): ManiSkill's for the arm, stiff for the base.
ARM_DRIVE = (1e3, 1e2, 100.0)
BASE_DRIVE = (1e6, 1e5, 1e6)
GRIPPER_DRIVE = (1e3, 1e2, 40.0)
IK_TOLERANCE = 1e-3  # position error (m) + 0.1 m/rad x orientation error accepted
IK_RANDOM_SEEDS = 24
# Elbow up, forearm level: near most reaching poses in front of the base.
REACH_SEED = (0.0, 0.2, 0.0, 1.6, 0.0, -1.8, 0.0)


@dataclass(frozen=True)
class IkResult:
    qpos: np.ndarray  # arm joints, in ARM_JOINTS order
    error: float


class Fetch:
    def __init__(self, scene: sapien.Scene, ground: sapien.Entity) -> None:
        loader = scene.create_urdf_loader()
        loader.fix_root_link = True
        self.articulation = loader.load(str(fetch_urdf()))
        self.articulation.set_root_pose(sapien.Pose())
        self.links = {link.name: link for link in self.articulation.get_links()}
        self.joints = {j.name: j for j in self.articulation.get_active_joints()}
        names = list(self.joints)
        self.base_index = [names.index(n) for n in BASE_JOINTS]
        self.arm_index = [names.index(n) for n in ARM_JOINTS]
        self.gripper_index = [names.index(n) for n in GRIPPER_JOINTS]
        self.torso_index = names.index("torso_lift_joint")
        self.limits = np.asarray(self.articulation.get_qlimits(), dtype=np.float64)
        # The rolls have no limits: PhysX wraps their positions like the base's yaw.
        self._continuous = np.isinf(self.limits[self.arm_index, 0])
        self.tcp = self.links[TCP_LINK]
        self._yaw_goal = 0.0  # the base's yaw target, as any turn of it (see anchor_drives)
        self._arm_goal = np.asarray(ARM_REST, dtype=np.float64)  # as commanded, unwrapped
        self._tcp_index = list(self.links).index(TCP_LINK)
        self._ik = self.articulation.create_pinocchio_model()
        self._ik_mask = np.zeros(len(names), dtype=np.int32)
        self._ik_mask[self.arm_index] = 1
        # The arm in the base's vertical plane (no rolls): nothing sticks out sideways,
        # so a carried object passes doorways.
        self._planar_mask = np.zeros(len(names), dtype=np.int32)
        self._planar_mask[[names.index(n) for n in PLANAR_JOINTS]] = 1
        self._planar = np.array([n in PLANAR_JOINTS for n in ARM_JOINTS])
        for link in self.articulation.get_links():
            link.disable_gravity = True
        for name in ("base_link", "l_wheel_link", "r_wheel_link"):
            _share_bit(self.links[name].get_collision_shapes())
        for component in ground.components:
            if isinstance(component, sapien.physx.PhysxRigidStaticComponent):
                _share_bit(component.get_collision_shapes())
        for name, joint in self.joints.items():
            gains = (
                BASE_DRIVE
                if name in BASE_JOINTS
                else GRIPPER_DRIVE
                if name in GRIPPER_JOINTS
                else ARM_DRIVE
            )
            joint.set_drive_properties(*gains)

    # -- state ---------------------------------------------------------------------------
    def qpos(self) -> np.ndarray:
        return np.asarray(self.articulation.get_qpos(), dtype=np.float64)

    def base(self) -> tuple[float, float, float]:
        x, y, yaw = self.qpos()[self.base_index]
        return float(x), float(y), float(yaw)

    def arm(self) -> np.ndarray:
        """The arm joints, each continuous one as the turn nearest its goal: the reading
        PhysX's wrap (see anchor_drives) does not jump, so it compares with the goals."""
        return _near_turn(self.qpos()[self.arm_index], self._arm_goal, self._continuous)

    def arm_target(self) -> np.ndarray:
        """The arm's drive targets as PhysX holds them (float32), each continuous one as
        the turn of its goal."""
        joints = list(self.joints.values())
        held = np.array([float(joints[i].get_drive_target()[0]) for i in self.arm_index])
        return _near_turn(held, self._arm_goal, self._continuous)

    def tcp_pose(self) -> sapien.Pose:
        return self.tcp.entity_pose

    # -- commands ------------------------------------------------------------------------
    def reset(self, x_m: float, y_m: float, yaw_rad: float) -> None:
        """Place the robot at a floor pose with the torso up, the arm at rest and the
        gripper open (positions and drive targets)."""
        q = self.qpos()
        q[self.base_index] = (x_m, y_m, yaw_rad)
        q[self.torso_index] = TORSO_UP_M
        q[self.arm_index] = ARM_REST
        q[self.gripper_index] = GRIPPER_OPEN_M
        self.articulation.set_qpos(q)
        self.articulation.set_qvel(np.zeros_like(q))
        for joint, target in zip(self.joints.values(), q, strict=True):
            joint.set_drive_target(float(target))
        self._yaw_goal = yaw_rad
        self._arm_goal = np.asarray(ARM_REST, dtype=np.float64)

    def drive_base(self, x_m: float, y_m: float, yaw_rad: float) -> None:
        """Drive the base towards a floor pose (the yaw as any turn of it)."""
        self._yaw_goal = yaw_rad
        joints = list(self.joints.values())
        for index, target in zip(self.base_index[:2], (x_m, y_m), strict=True):
            joints[index].set_drive_target(float(target))
        self.anchor_drives()

    def anchor_drives(self) -> None:
        """Express the goals of the continuous joints (the base's yaw, the arm's rolls) as
        the turns nearest their positions now; called before every physics step. PhysX
        keeps a continuous joint's position in [-2 pi, 2 pi) and jumps it by 4 pi when it
        leaves that range, while a drive target stays where it was set: a target beyond
        2 pi outlives such a jump and the drive spins the joint back a turn, again and
        again (the base did, after a half turn ending at 2 pi; the wrist roll did, when
        a place's IK put it at -7.5 rad, and the arm missed its pose by 5.96 rad)."""
        _, _, yaw_now = self.base()
        target = yaw_now + wrap_angle(self._yaw_goal - yaw_now)
        self.joints[BASE_JOINTS[2]].set_drive_target(float(target))
        now = self.qpos()[self.arm_index]
        anchored = _near_turn(self._arm_goal, now, self._continuous)
        joints = list(self.joints.values())
        for index, goal, continuous in zip(self.arm_index, anchored, self._continuous, strict=True):
            if continuous:
                joints[index].set_drive_target(float(goal))

    def drive_arm(self, qpos: np.ndarray) -> None:
        """Drive the arm towards joint positions (a continuous joint's as any turn)."""
        self._arm_goal = np.asarray(qpos, dtype=np.float64).copy()
        joints = list(self.joints.values())
        for index, target in zip(self.arm_index, qpos, strict=True):
            joints[index].set_drive_target(float(target))
        self.anchor_drives()

    def drive_gripper(self, opening_m: float) -> None:
        joints = list(self.joints.values())
        for index in self.gripper_index:
            joints[index].set_drive_target(float(opening_m))

    # -- kinematics ----------------------------------------------------------------------
    def solve_arm(
        self,
        tcp_world: sapien.Pose,
        seeds: list[np.ndarray],
        *,
        planar: bool = False,
        seeds_only: bool = False,
    ) -> IkResult | None:
        """Arm joints that put the TCP at `tcp_world` with the base and torso as they
        are now, within joint limits, nearest the current arm pose. The IK is started
        from each seed, then from `REACH_SEED` and a fixed series of pseudo-random seeds
        (seeded, so the choice is deterministic) until one solution lies within limits.
        None if none does. `planar`: keep the arm in the base's vertical plane (the
        full arm only if that fails), for poses that must fit through doorways."""
        q_now = self.qpos()
        current = self.arm()
        lo, hi = self.limits[self.arm_index].T
        rng = np.random.default_rng(0)
        finite_lo, finite_hi = np.where(np.isinf(lo), -np.pi, lo), np.where(np.isinf(hi), np.pi, hi)
        extra = (
            []
            if seeds_only
            else [np.asarray(REACH_SEED)]
            + [rng.uniform(finite_lo, finite_hi) for _ in range(IK_RANDOM_SEEDS)]
        )
        best: IkResult | None = None
        planar_seeds = (
            []
            if not planar
            else [np.where(self._planar, seed, 0.0) for seed in [*seeds, np.asarray(REACH_SEED)]]
        )
        tries = [(seed, self._planar_mask) for seed in planar_seeds] + [
            (seed, self._ik_mask) for seed in [*seeds, *extra]
        ]
        for number, (seed, mask) in enumerate(tries):
            if best is not None and (number >= len(planar_seeds) or mask is self._ik_mask):
                break
            start = q_now.copy()
            start[self.arm_index] = seed
            q, _, _ = self._ik.compute_inverse_kinematics(
                self._tcp_index,
                tcp_world,
                initial_qpos=start,
                active_qmask=mask,
                max_iterations=300,
            )
            q = np.asarray(q, dtype=np.float64)
            arm = _nearest_turn(q[self.arm_index], current, lo, hi)
            if arm is None:
                continue
            q[self.arm_index] = arm
            error = self._pose_error(q, tcp_world)
            if error <= IK_TOLERANCE and (
                best is None or _travel(arm, current) < _travel(best.qpos, current)
            ):
                best = IkResult(arm, error)
        return best

    def pose_error(self, target: sapien.Pose) -> float:
        """How far the TCP is from `target` now (metres + 0.1 m per radian)."""
        return self._pose_error(self.qpos(), target)

    def _pose_error(self, q: np.ndarray, target: sapien.Pose) -> float:
        self._ik.compute_forward_kinematics(q)
        reached = self._ik.get_link_pose(self._tcp_index)
        dp = np.linalg.norm(np.asarray(reached.p) - np.asarray(target.p))
        dq = abs(float(np.dot(reached.q, target.q)))
        return float(dp + 2 * math.acos(min(1.0, dq)) * 0.1)


def gripper_target(position: tuple[float, float, float], yaw_rad: float) -> sapien.Pose:
    """A level TCP pose at `position`, approaching along `yaw_rad` (fingers close
    horizontally)."""
    return sapien.Pose(list(position), yaw_quat(yaw_rad))


def _nearest_turn(
    arm: np.ndarray, current: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray | None:
    """The same arm pose with each angle moved by whole turns: continuous joints to the
    turn nearest the current pose, limited ones into their limits (None if impossible)."""
    result = arm.copy()
    for k in range(len(arm)):
        if math.isinf(lo[k]):
            result[k] = current[k] + wrap_angle(arm[k] - current[k])
            continue
        turned = (
            arm[k]
            if lo[k] - 1e-4 <= arm[k] <= hi[k] + 1e-4
            else (lo[k] + (arm[k] - lo[k]) % (2 * math.pi))
        )
        if turned > hi[k] + 1e-4:
            return None
        result[k] = min(max(turned, lo[k]), hi[k])
    return result


def _near_turn(angles: np.ndarray, reference: np.ndarray, continuous: np.ndarray) -> np.ndarray:
    """`angles` with each continuous one moved by the whole turns that bring it nearest
    `reference`; an angle already nearest stays bit for bit (no turn: no rounding, so the
    physics, and re-simulation of recorded runs, is as before where nothing wraps)."""
    turns = np.where(continuous, np.round((reference - angles) / (2 * math.pi)), 0.0)
    return np.where(turns == 0.0, angles, angles + turns * 2 * math.pi)


def _travel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)))


def _share_bit(shapes: list[sapien.physx.PhysxCollisionShape]) -> None:
    for shape in shapes:
        groups = shape.get_collision_groups()
        groups[2] |= NO_GROUND_CONTACT_BIT
        shape.set_collision_groups(groups)
