"""The simulated world for Foxglove's 3D panel: frame transforms and scene entities.

Rules (frames as in schemas/scene3d.py):
- `transforms` gives, at a step, every robot link in its parent link's frame (the root in
  `world`), every object in `world`, and every camera's optical frame in `world` (cameras
  are stationary: the same each time, so a viewer that joins late still has them).
- `scene_entities` draws what the scene file says: walls and furniture as boxes in
  `world`, each object as its shape (box or upright cylinder) at the origin of its own
  frame, so the transforms move it. Colours are the scene's, opaque.
- `SceneKeeper` sends the entities once, then again only when the set of objects
  changes (one added: drawn; one removed: deleted by id).
Reading the world never changes it (re-simulation stays bit-exact).
"""

from __future__ import annotations

import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import Time
from schemas.scene3d import (
    WORLD_FRAME,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    DeletionType,
    FrameTransform,
    FrameTransforms,
    Quaternion,
    SceneEntity,
    SceneEntityDeletion,
    ScenePose,
    SceneUpdate,
    Vector3,
)
from services.sim.geometry import look_at, optical_pose
from services.sim.world import WALL_RGB, SimWorld, wall_boxes
from services.world.scene import Box, Cylinder, SceneObject

ROBOT_PREFIX = "robot/"
OBJECT_PREFIX = "object/"
CAMERA_PREFIX = "camera/"  # as the camera images' frame_id (services/sim/camera.py)
FURNITURE_PREFIX = "furniture/"
WALLS_ID = "walls"
_IDENTITY = ScenePose(
    position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
)


def object_frame(name: str) -> str:
    return OBJECT_PREFIX + name


def robot_frame(link: str) -> str:
    return ROBOT_PREFIX + link


def transforms(world: SimWorld) -> FrameTransforms:
    """Every frame of `world` at its current step."""
    stamp = Time.from_ns(world.stamp_ns)
    found: list[FrameTransform] = []
    for link in world.robot.articulation.get_links():
        parent = link.get_parent()
        pose = link.entity_pose if parent is None else parent.entity_pose.inv() * link.entity_pose
        frame = WORLD_FRAME if parent is None else robot_frame(parent.name)
        found.append(_transform(stamp, frame, robot_frame(link.name), pose))
    for name, entity in sorted(world.objects.items()):
        found.append(_transform(stamp, WORLD_FRAME, object_frame(name), entity.pose))
    for camera in world.scene.spec.cameras:
        pose = optical_pose(look_at(camera.position_m, camera.look_at_m))
        found.append(_transform(stamp, WORLD_FRAME, CAMERA_PREFIX + camera.name, pose))
    return FrameTransforms(stamp_ns=world.stamp_ns, transforms=tuple(found), step=world.step)


def scene_entities(world: SimWorld, objects: list[str]) -> list[SceneEntity]:
    """The walls, every piece of furniture, and the named objects."""
    stamp = Time.from_ns(world.stamp_ns)
    spec = world.scene.spec
    walls = [_cube(center, half, WALL_RGB) for center, half in wall_boxes(world.scene)]
    entities = [SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id=WALLS_ID, cubes=tuple(walls))]
    entities += [
        SceneEntity(
            timestamp=stamp,
            frame_id=WORLD_FRAME,
            id=FURNITURE_PREFIX + f.name,
            cubes=tuple(_cube(p.center_m, p.half_size_m, f.color_rgb) for p in f.parts),
        )
        for f in spec.furniture
    ]
    return entities + [_object_entity(stamp, world.scene.object(name)) for name in objects]


class SceneKeeper:
    """What `sim/scene` should say next: everything at first, then what changed."""

    def __init__(self) -> None:
        self.drawn: list[str] | None = None  # objects drawn so far; None: nothing sent yet

    def update(self, world: SimWorld) -> SceneUpdate | None:
        """The update that brings a viewer to `world` (None if it has it already)."""
        now = sorted(world.objects)
        if now == self.drawn:
            return None
        stamp = Time.from_ns(world.stamp_ns)
        if self.drawn is None:
            entities = scene_entities(world, now)
            deletions: list[SceneEntityDeletion] = []
        else:
            added = [n for n in now if n not in self.drawn]
            entities = [_object_entity(stamp, world.scene.object(n)) for n in added]
            deletions = [
                SceneEntityDeletion(
                    timestamp=stamp, type=DeletionType.MATCHING_ID, id=object_frame(n)
                )
                for n in self.drawn
                if n not in now
            ]
        self.drawn = now
        return SceneUpdate(
            stamp_ns=world.stamp_ns,
            deletions=tuple(deletions),
            entities=tuple(entities),
            step=world.step,
        )


def _object_entity(stamp: Time, obj: SceneObject) -> SceneEntity:
    color = _color(obj.color_rgb)
    frame = object_frame(obj.name)
    match obj.shape:
        case Cylinder(radius_m=r, height_m=h):
            size = Vector3(x=2 * r, y=2 * r, z=h)
            cylinder = CylinderPrimitive(pose=_IDENTITY, size=size, color=color)
            return SceneEntity(timestamp=stamp, frame_id=frame, id=frame, cylinders=(cylinder,))
        case Box(half_size_m=half):
            cube = _cube((0.0, 0.0, 0.0), half, obj.color_rgb)
            return SceneEntity(timestamp=stamp, frame_id=frame, id=frame, cubes=(cube,))
    raise AssertionError(obj.shape)


def _cube(
    center: tuple[float, float, float],
    half: tuple[float, float, float],
    rgb: tuple[float, float, float],
) -> CubePrimitive:
    x, y, z = center
    hx, hy, hz = half
    pose = ScenePose(position=Vector3(x=x, y=y, z=z), orientation=_IDENTITY.orientation)
    return CubePrimitive(pose=pose, size=Vector3(x=2 * hx, y=2 * hy, z=2 * hz), color=_color(rgb))


def _color(rgb: tuple[float, float, float]) -> Color:
    return Color(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0)


def _transform(stamp: Time, parent: str, child: str, pose: sapien.Pose) -> FrameTransform:
    w, x, y, z = (float(v) for v in pose.q)
    px, py, pz = (float(v) for v in pose.p)
    return FrameTransform(
        timestamp=stamp,
        parent_frame_id=parent,
        child_frame_id=child,
        translation=Vector3(x=px, y=py, z=pz),
        rotation=Quaternion(x=x, y=y, z=z, w=w),
    )
