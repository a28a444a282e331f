"""The SAPIEN world built from a scene file, and the step counter that owns sim time.

Determinism (NOTES.md): PhysX on the CPU gives bit-identical poses for the same scene
built in the same order with the same inputs at the same steps. So the build order is
fixed (ground, walls in the scene's room order, furniture, objects, robot, cameras are
renderer-only) and every change of the world (a disturbance, a grasp) is applied
between steps by the caller, which records the step. Restoring a snapshot is not
bit-exact: a re-simulation replays from step 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sapien  # type: ignore[import-untyped]  # ships no type information

from services.sim.assets import cache_dir, marker_obj
from services.sim.fetch import Fetch
from services.sim.geometry import rpy_quat, yaw_quat
from services.world.scene import Box, Cylinder, Scene, SceneObject, shared_wall

WALL_RGB = (0.85, 0.85, 0.8)
# SAPIEN's cylinder axis is x; this turns it upright (z).
_UPRIGHT = sapien.Pose(q=[0.7071067811865476, 0.0, 0.7071067811865476, 0.0])


def object_height_m(obj: SceneObject) -> float:
    match obj.shape:
        case Cylinder(height_m=h):
            return h
        case Box(half_size_m=(_, _, hz)):
            return 2 * hz
    raise AssertionError(obj.shape)


def object_half_width_m(obj: SceneObject) -> float:
    """Half of the widest horizontal extent (what the gripper spans, what a spot needs)."""
    match obj.shape:
        case Cylinder(radius_m=r):
            return r
        case Box(half_size_m=(hx, hy, _)):
            return float(np.hypot(hx, hy))
    raise AssertionError(obj.shape)


@dataclass
class SimWorld:
    """A built scene: SAPIEN objects by name, the robot, and the step counter."""

    scene: Scene
    sapien_scene: sapien.Scene
    robot: Fetch
    objects: dict[str, sapien.Entity]
    step: int = 0
    dt_s: float = field(init=False)

    def __post_init__(self) -> None:
        self.dt_s = self.scene.spec.physics.dt_s

    @property
    def dt_ns(self) -> int:
        return round(self.dt_s * 1e9)

    @property
    def stamp_ns(self) -> int:
        return self.step * self.dt_ns

    def advance(self) -> None:
        """One physics step of `dt_s`."""
        self.robot.anchor_drives()
        self.sapien_scene.step()
        self.step += 1

    def object_pose(self, name: str) -> sapien.Pose | None:
        entity = self.objects.get(name)
        return None if entity is None else entity.pose

    def body(self, name: str) -> sapien.physx.PhysxRigidDynamicComponent:
        component = self.objects[name].find_component_by_type(
            sapien.physx.PhysxRigidDynamicComponent
        )
        assert component is not None
        return component

    def place_object(self, name: str, pose: sapien.Pose) -> None:
        """Put an object at `pose`, at rest (a person set it down there)."""
        body = self.body(name)
        self.objects[name].set_pose(pose)
        body.set_linear_velocity([0.0, 0.0, 0.0])
        body.set_angular_velocity([0.0, 0.0, 0.0])

    def remove_object(self, name: str) -> None:
        self.sapien_scene.remove_entity(self.objects.pop(name))

    def add_object(self, obj: SceneObject, pose: sapien.Pose) -> None:
        self.objects[obj.name] = _build_object(self.sapien_scene, obj, pose, _markers())


def _markers() -> Path:
    return cache_dir() / "markers"


def build_world(scene: Scene) -> SimWorld:
    """Build the SAPIEN scene of `scene` in its fixed order, the robot at its start."""
    spec = scene.spec
    sapien.physx.set_scene_config(
        gravity=[0.0, 0.0, -spec.physics.gravity_m_s2], enable_enhanced_determinism=True
    )
    friction = spec.physics.friction
    sapien.physx.set_default_material(friction, friction, 0.0)
    world = sapien.Scene()
    world.set_timestep(spec.physics.dt_s)
    world.set_ambient_light([0.45, 0.45, 0.45])
    world.add_directional_light([0.3, 0.2, -1.0], [0.75, 0.75, 0.75])
    ground = world.add_ground(0.0, render_half_size=[6.0, 6.0])
    for index, (center, half) in enumerate(wall_boxes(scene)):
        _static_box(world, f"wall{index}", center, half, WALL_RGB)
    for furniture in spec.furniture:
        builder = world.create_actor_builder()
        for part in furniture.parts:
            pose = sapien.Pose(list(part.center_m))
            builder.add_box_collision(pose, list(part.half_size_m))
            builder.add_box_visual(pose, list(part.half_size_m), material=list(furniture.color_rgb))
        builder.set_name(furniture.name)
        builder.build_static(furniture.name)
    objects: dict[str, sapien.Entity] = {}
    for obj in spec.objects:
        region = scene.region(obj.on)
        z = region.min_m[2] + object_height_m(obj) / 2
        pose = sapien.Pose([obj.at_m[0], obj.at_m[1], z], yaw_quat(obj.yaw_rad))
        objects[obj.name] = _build_object(world, obj, pose, _markers())
    robot = Fetch(world, ground)
    start = spec.robot.start
    robot.reset(start.x_m, start.y_m, start.yaw_rad)
    built = SimWorld(scene=scene, sapien_scene=world, robot=robot, objects=objects)
    built.advance()  # link poses follow set_qpos only after a step
    return built


def _build_object(
    world: sapien.Scene, obj: SceneObject, pose: sapien.Pose, markers: Path
) -> sapien.Entity:
    builder = world.create_actor_builder()
    color = list(obj.color_rgb)
    match obj.shape:
        case Cylinder(radius_m=r, height_m=h):
            volume = np.pi * r * r * h
            builder.add_cylinder_collision(_UPRIGHT, r, h / 2, density=obj.mass_kg / volume)
            builder.add_cylinder_visual(_UPRIGHT, r, h / 2, material=color)
        case Box(half_size_m=half):
            volume = 8 * half[0] * half[1] * half[2]
            builder.add_box_collision(half_size=list(half), density=obj.mass_kg / volume)
            builder.add_box_visual(half_size=list(half), material=color)
    mount = obj.marker.mount
    builder.add_visual_from_file(
        str(marker_obj(obj.marker.id, obj.marker.size_m, markers)),
        sapien.Pose(list(mount.position_m), rpy_quat(*mount.rpy_rad)),
    )
    builder.set_name(obj.name)
    entity = builder.build(obj.name)
    entity.set_pose(pose)
    return entity


def _static_box(
    world: sapien.Scene,
    name: str,
    center: tuple[float, float, float],
    half: tuple[float, float, float],
    color: tuple[float, float, float],
) -> None:
    builder = world.create_actor_builder()
    builder.add_box_collision(half_size=list(half))
    builder.add_box_visual(half_size=list(half), material=list(color))
    builder.build_static(name).set_pose(sapien.Pose(list(center)))


Vec3 = tuple[float, float, float]


def wall_boxes(scene: Scene) -> list[tuple[Vec3, Vec3]]:
    """Boxes (centre, half size) of the walls two rooms share, each cut at its doorways."""
    spec = scene.spec
    height, thickness = spec.walls.height_m, spec.walls.thickness_m
    boxes: list[tuple[Vec3, Vec3]] = []
    rooms = spec.rooms
    for i, a in enumerate(rooms):
        for b in rooms[i + 1 :]:
            wall = shared_wall(a, b)
            if wall is None:
                continue
            axis, at = wall
            other = 1 - axis
            lo = max(a.min_m[other], b.min_m[other])
            hi = min(a.max_m[other], b.max_m[other])
            gaps = sorted(
                (d.center_m[other] - d.width_m / 2, d.center_m[other] + d.width_m / 2)
                for d in spec.doorways
                if set(d.rooms) == {a.name, b.name}
            )
            for start, end in _pieces(lo, hi, gaps):
                middle, half_length = (start + end) / 2, (end - start) / 2
                center = [0.0, 0.0, height / 2]
                half = [0.0, 0.0, height / 2]
                center[axis], half[axis] = at, thickness / 2
                center[other], half[other] = middle, half_length
                boxes.append(((center[0], center[1], center[2]), (half[0], half[1], half[2])))
    return boxes


def _pieces(lo: float, hi: float, gaps: list[tuple[float, float]]) -> list[tuple[float, float]]:
    pieces, start = [], lo
    for gap_lo, gap_hi in gaps:
        if gap_lo > start:
            pieces.append((start, gap_lo))
        start = max(start, gap_hi)
    if hi > start:
        pieces.append((start, hi))
    return pieces
