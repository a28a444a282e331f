"""The simulation loop: skill calls, cancels and disturbances applied at step boundaries,
the running skill's controller stepped before each physics step, camera frames when due.

Same interface as the symbolic robot (services/skills/symbolic.py), so one kind of bus
adapter serves both. Rules:
- One skill at a time; a call while another runs is refused as busy. Calls the SAPIEN
  robot cannot carry out (an action it has no skill for, another robot, a base it has no
  dock at) are refused with the reason; everything else is accepted and then succeeds
  or fails by what the physics shows.
- Every accepted input is recorded with the step it takes effect at (`inputs`, as the
  wire's `SimInput`), so a run is re-simulated by re-applying them (`take`) at their
  steps, in their order, to a freshly built world.
- A disturbance takes effect at its step (`AtStep`), at the next step boundary (no
  trigger), or when a skill of its action (and args) reaches its status (`OnSkill`; for
  "started", after the controller took its look at the world).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import Pose as WirePose
from schemas.disturb import AddObject, AtStep, Disturbance, MoveObject, RemoveObject
from schemas.sim import SimInput
from schemas.skills import SkillCall, SkillStatus
from services.sim.geometry import yaw_quat
from services.sim.motion import NoRoute, entry_pose, route
from services.sim.placement import free_spot, reach_point
from services.sim.skills import (
    Controller,
    Hand,
    SkillFailed,
    detach,
    drive_skill,
    grasp_skill,
    place_skill,
)
from services.sim.world import SimWorld, object_height_m
from services.world.disturbance_script import fired_on
from services.world.region_map import RegionMap
from services.world.robot import SkillRefused
from services.world.scene import Pose2D, region_map_of

UNSUPPORTED = {
    "give": "the scene models no humans to hand things to",
    "arrange": "the SAPIEN robot has no skill for arranging flowers yet",
    "pick": "the SAPIEN robot has no skill for picking flowers yet",
    "pour": "the SAPIEN robot has no skill for pouring yet",
    "drink": "the scene models no humans to drink",
}


@dataclass(frozen=True)
class SkillUpdate:
    skill_id: str
    action: str
    args: tuple[str, ...]
    status: SkillStatus
    reason: str = ""


@dataclass(frozen=True)
class WorldChange:
    """A disturbance applied: where `object` is now (`base` "" if in no region or gone)."""

    disturbance_id: str
    object: str
    base: str


Output = SkillUpdate | WorldChange


@dataclass
class _Running:
    call: SkillCall
    controller: Controller | None  # None: failed when it started
    reason: str = ""


@dataclass
class Simulation:
    world: SimWorld
    hand: Hand = field(default_factory=Hand)
    running: _Running | None = None
    pending: list[Disturbance] = field(default_factory=list)
    inputs: list[SimInput] = field(default_factory=list)
    region_map: RegionMap = field(init=False)

    def __post_init__(self) -> None:
        self.region_map = region_map_of(self.world.scene)

    @property
    def step(self) -> int:
        return self.world.step

    # -- inputs --------------------------------------------------------------------------
    def call(self, call: SkillCall) -> int:
        """Accept `call` (return the step it starts at) or raise SkillRefused."""
        if self.running is not None:
            raise SkillRefused(
                f"busy with skill {self.running.call.skill_id!r} ({self.running.call.action})",
                busy=True,
            )
        self._check(call)
        self._record(call=call)
        try:
            self.running = _Running(call, self._controller(call))
        except (SkillFailed, NoRoute) as failure:
            self.running = _Running(call, None, str(failure))
        return self.step

    def cancel(self, skill_id: str) -> SkillUpdate:
        """Stop the running skill now; the arm and base hold where they are."""
        running = self.running
        if running is None or running.call.skill_id != skill_id:
            raise SkillRefused(f"skill {skill_id!r} is not running")
        self._record(cancel=skill_id)
        self.running = None
        self._hold_still()
        call = running.call
        return SkillUpdate(
            call.skill_id, call.action, tuple(call.args), SkillStatus.FAILED, "cancelled"
        )

    def disturb(self, disturbance: Disturbance) -> None:
        change = disturbance.change
        name = change.object
        where = f"disturbance {disturbance.disturbance_id!r}"
        scene = self.world.scene
        if name not in {o.name for o in scene.spec.objects}:
            raise SkillRefused(f"{where}: the scene has no object {name!r}")
        match change:
            case MoveObject(to=to) | AddObject(to=to) if to and to not in {
                f.name for f in scene.spec.furniture
            }:
                raise SkillRefused(f"{where}: the scene has no furniture {to!r}")
            case MoveObject(to="", pose=None) | AddObject(to="", pose=None):
                raise SkillRefused(f"{where}: say where to, a furniture (to) or a pose")
        self._record(disturbance=disturbance)
        self.pending.append(disturbance)

    def take(self, recorded: SimInput) -> list[Output]:
        """Re-apply a recorded input (re-simulation): the same call, cancel or
        disturbance at the current step; what it output. SkillRefused if refused."""
        if recorded.call is not None:
            self.call(recorded.call)
            return self.started()
        if recorded.disturbance is not None:
            self.disturb(recorded.disturbance)
            return []
        return [self.cancel(recorded.cancel)]

    def _record(
        self,
        *,
        call: SkillCall | None = None,
        cancel: str = "",
        disturbance: Disturbance | None = None,
    ) -> None:
        self.inputs.append(
            SimInput(
                stamp_ns=self.world.stamp_ns,
                step=self.step,
                seq=len(self.inputs),
                call=call,
                cancel=cancel,
                disturbance=disturbance,
            )
        )

    # -- time ----------------------------------------------------------------------------
    def started(self) -> list[Output]:
        """Outputs of the call just accepted: its STARTED event and triggered disturbances."""
        assert self.running is not None
        call = self.running.call
        return [
            SkillUpdate(call.skill_id, call.action, tuple(call.args), SkillStatus.STARTED),
            *self._triggered(call, SkillStatus.STARTED),
        ]

    def advance(self) -> list[Output]:
        """One step: due disturbances, the running skill's controller, one physics step."""
        outputs: list[Output] = []
        due = [
            d
            for d in self.pending
            if d.when is None or (isinstance(d.when, AtStep) and d.when.step <= self.step + 1)
        ]
        outputs += [self._apply(d) for d in due]
        running = self.running
        finished: SkillUpdate | None = None
        if running is not None:
            reason = running.reason if running.controller is None else running.controller.step()
            if reason is not None:
                self.running = None
                call = running.call
                status = SkillStatus.SUCCEEDED if reason == "" else SkillStatus.FAILED
                if status is SkillStatus.FAILED:
                    self._hold_still()
                finished = SkillUpdate(call.skill_id, call.action, tuple(call.args), status, reason)
        self.world.advance()
        if finished is not None and running is not None:
            outputs += [finished, *self._triggered(running.call, finished.status)]
        return outputs

    def base_of(self, name: str) -> str:
        """The furniture whose region holds object `name` now ("" if none or gone)."""
        pose = self.world.object_pose(name)
        if pose is None:
            return ""
        region = self.region_map.entered(tuple(float(v) for v in pose.p))  # type: ignore[arg-type]
        return "" if region is None else region.base

    # -- internals -----------------------------------------------------------------------
    def _check(self, call: SkillCall) -> None:
        scene = self.world.scene
        if call.action in UNSUPPORTED:
            raise SkillRefused(f"no skill for {call.action}: {UNSUPPORTED[call.action]}")
        arity = {"move": 3, "approach": 3, "grasp": 3, "drop": 3}
        if call.action not in arity:
            raise SkillRefused(f"no skill for action {call.action!r}")
        if len(call.args) != arity[call.action]:
            raise SkillRefused(
                f"{call.action} takes {arity[call.action]} arguments, got {list(call.args)}"
            )
        if call.args[0] != scene.spec.robot.name:
            raise SkillRefused(
                f"the simulated robot is {scene.spec.robot.name}, not {call.args[0]!r}"
            )
        furniture = {f.name for f in scene.spec.furniture}
        rooms = {r.name for r in scene.spec.rooms}
        objects = {o.name for o in scene.spec.objects}
        match call.action, call.args[1:]:
            case "move", (to, start) if to not in rooms or start not in rooms:
                raise SkillRefused(
                    f"move: the scene has no room {to if to not in rooms else start!r}"
                )
            case "approach", (base, _) if base not in furniture:
                raise SkillRefused(f"approach: the robot has no docking pose at {base!r}")
            case (("grasp" | "drop"), (obj, base)) if obj not in objects or base not in furniture:
                raise SkillRefused(
                    f"{call.action}: the scene has no object {obj!r} on furniture {base!r}"
                )

    def _controller(self, call: SkillCall) -> Controller:
        world, scene = self.world, self.world.scene
        x, y, yaw = world.robot.base()
        here = Pose2D(x_m=x, y_m=y, yaw_rad=yaw)
        match call.action, call.args[1:]:
            case "move", (to, start):
                room = scene.room_of(x, y)
                if room is None or room.name != start:
                    raise SkillFailed(
                        f"{scene.spec.robot.name} is in {room.name if room else 'no room'}, not {start}"
                    )
                goal = entry_pose(scene, to, start)
                return drive_skill(world, self.hand, route(scene, here, goal), goal, to)
            case "approach", (base, _):
                goal = scene.furniture(base).dock
                return drive_skill(
                    world, self.hand, route(scene, here, goal), goal, f"the docking pose at {base}"
                )
            case "grasp", (obj, base):
                return grasp_skill(world, self.hand, obj, base)
            case "drop", (obj, base):
                return place_skill(world, self.hand, obj, base)
        raise AssertionError(call.action)

    def _hold_still(self) -> None:
        """Hold base and arm where they are (after a cancel or a failure)."""
        robot = self.world.robot
        robot.drive_base(*robot.base())
        robot.drive_arm(robot.arm())

    def _triggered(self, call: SkillCall, status: SkillStatus) -> list[Output]:
        fired = fired_on(self.pending, call.action, tuple(call.args), status)
        return [self._apply(d) for d in fired]

    def _apply(self, disturbance: Disturbance) -> WorldChange:
        self.pending.remove(disturbance)
        change = disturbance.change
        world = self.world
        name = change.object
        if self.hand.grip is not None and self.hand.grip.name == name:
            detach(self.hand.grip)  # a person takes it out of the gripper
            self.hand.grip = None
        match change:
            case RemoveObject():
                if name in world.objects:
                    world.remove_object(name)
            case MoveObject() | AddObject():
                pose = self._target_pose(name, change.to, change.pose)
                if pose is not None:
                    if name in world.objects:
                        world.place_object(name, pose)
                    else:
                        world.add_object(world.scene.object(name), pose)
        return WorldChange(disturbance.disturbance_id, name, self.base_of(name))

    def _target_pose(self, name: str, to: str, pose: object) -> sapien.Pose | None:
        scene = self.world.scene
        obj = scene.object(name)
        if to:
            others = [e.pose.p for other, e in self.world.objects.items() if other != name]
            spot = free_spot(scene, to, obj, others, reach_point(scene.furniture(to).dock))
            if spot is None:
                return None  # no room: the person keeps it (it stays where it was)
            x, y, z = spot
            return sapien.Pose([x, y, z + object_height_m(obj) / 2], yaw_quat(obj.yaw_rad))
        assert isinstance(pose, WirePose)
        qx, qy, qz, qw = pose.orientation
        return sapien.Pose(list(pose.position), [qw, qx, qy, qz])
