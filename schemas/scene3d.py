"""The simulated world as Foxglove draws it in 3D: frame transforms and scene entities.

The layouts are Foxglove's well-known `foxglove.FrameTransforms` and `foxglove.SceneUpdate`
(field for field, as their JSON Schemas in services/recorder/foxglove_schemas/ give them),
plus our `stamp_ns` and `step`, which those schemas allow. The recorder records them with
Foxglove's schemas, so a run opened in Foxglove shows the scene moving beside the camera
image. Like `sim/truth`, they are for people and tests: decision services never read them.

Frames: `world` (z up, metres); `robot/<link>` for every link of the robot, each given in
its parent link's frame (the root link in `world`); `object/<name>` for every object;
`camera/<name>` for each camera's optical frame (OpenCV: z forward, x right, y down), the
frame its images are in.
"""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Message, Topic
from schemas.camera import Time

WORLD_FRAME = "world"


class Vector3(msgspec.Struct, frozen=True, kw_only=True):
    x: float
    y: float
    z: float


class Quaternion(msgspec.Struct, frozen=True, kw_only=True):
    x: float
    y: float
    z: float
    w: float


class FrameTransform(msgspec.Struct, frozen=True, kw_only=True):
    """Where `child_frame_id` is in `parent_frame_id`: its origin and its rotation."""

    timestamp: Time
    parent_frame_id: str
    child_frame_id: str
    translation: Vector3
    rotation: Quaternion


class FrameTransforms(Message, frozen=True, kw_only=True):
    """Every frame of the world at `step` (a camera frame step), in one message."""

    transforms: tuple[FrameTransform, ...]
    step: int = 0


class Color(msgspec.Struct, frozen=True, kw_only=True):
    """RGBA, each in 0..1."""

    r: float
    g: float
    b: float
    a: float


class ScenePose(msgspec.Struct, frozen=True, kw_only=True):
    position: Vector3
    orientation: Quaternion


class CubePrimitive(msgspec.Struct, frozen=True, kw_only=True):
    """A box centred at `pose`, `size` its full extents (not half)."""

    pose: ScenePose
    size: Vector3
    color: Color


class CylinderPrimitive(msgspec.Struct, frozen=True, kw_only=True):
    """A cylinder along the pose's z axis, centred at `pose`; `size` x, y the diameters,
    z the height; equal scales make it a cylinder (not a cone)."""

    pose: ScenePose
    size: Vector3
    bottom_scale: float = 1.0
    top_scale: float = 1.0
    color: Color


class Duration(msgspec.Struct, frozen=True, kw_only=True):
    sec: int
    nsec: int


class KeyValuePair(msgspec.Struct, frozen=True, kw_only=True):
    key: str
    value: str


class SceneEntity(msgspec.Struct, frozen=True, kw_only=True):
    """One thing drawn in `frame_id`. A zero `lifetime` lasts until it is replaced (same
    `id`) or deleted. The primitive kinds we never draw are always empty (Foxglove's
    schema requires every list)."""

    timestamp: Time
    frame_id: str
    id: str
    lifetime: Duration = Duration(sec=0, nsec=0)
    frame_locked: bool = True
    metadata: tuple[KeyValuePair, ...] = ()
    arrows: tuple[()] = ()
    cubes: tuple[CubePrimitive, ...] = ()
    spheres: tuple[()] = ()
    cylinders: tuple[CylinderPrimitive, ...] = ()
    lines: tuple[()] = ()
    triangles: tuple[()] = ()
    texts: tuple[()] = ()
    models: tuple[()] = ()


class DeletionType(enum.IntEnum):
    MATCHING_ID = 0
    ALL = 1


class SceneEntityDeletion(msgspec.Struct, frozen=True, kw_only=True):
    timestamp: Time
    type: DeletionType
    id: str = ""


class SceneUpdate(Message, frozen=True, kw_only=True):
    """Entities to draw (replacing those of the same id) and ones to delete, applied in
    that order by Foxglove: deletions first."""

    deletions: tuple[SceneEntityDeletion, ...] = ()
    entities: tuple[SceneEntity, ...] = ()
    step: int = 0


SIM_TF: Topic[FrameTransforms, None] = Topic(
    "sim/tf",
    FrameTransforms,
    doc="robot links, objects and cameras in the world frame, per camera frame (for viewers)",
)
SIM_SCENE: Topic[SceneUpdate, None] = Topic(
    "sim/scene",
    SceneUpdate,
    doc="furniture and objects as boxes and cylinders; again when objects come or go",
)
