"""A frame's detections for Foxglove's 3D panel (`perception/scene`), beside the
scene drawn by the simulation: where the camera put each object, not where it is.

Rules:
- One box per detected object and camera, id `detection/<camera>/<object>`, in the world
  frame at the estimated position and orientation, its edge six sigmas of the position
  uncertainty (at least `MIN_EDGE_M`), translucent green.
- A camera's next frame replaces its boxes: the objects it no longer shows are deleted
  by id, so the panel shows what the latest frame of each camera saw.
Viewers only: no decision service reads it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from schemas.camera import Time
from schemas.perception import ObjectObservation, ObjectObservations
from schemas.scene3d import (
    WORLD_FRAME,
    Color,
    CubePrimitive,
    DeletionType,
    KeyValuePair,
    Quaternion,
    SceneEntity,
    SceneEntityDeletion,
    ScenePose,
    SceneUpdate,
    Vector3,
)

PREFIX = "detection/"
MIN_EDGE_M = 0.02
SIGMAS = 6.0
DETECTION_RGBA = (0.1, 0.9, 0.2, 0.5)


def detection_id(camera: str, obj: str) -> str:
    return f"{PREFIX}{camera}/{obj}"


@dataclass
class DetectionScene:
    """Per camera, the ids its last frame drew."""

    drawn: dict[str, set[str]] = field(default_factory=dict)

    def update(self, frame: ObjectObservations) -> SceneUpdate:
        stamp = Time.from_ns(frame.stamp_ns)
        entities = tuple(_box(frame.camera, o, stamp) for o in frame.objects)
        now = {e.id for e in entities}
        gone = sorted(self.drawn.get(frame.camera, set()) - now)
        self.drawn[frame.camera] = now
        deletions = tuple(
            SceneEntityDeletion(timestamp=stamp, type=DeletionType.MATCHING_ID, id=i) for i in gone
        )
        return SceneUpdate(
            stamp_ns=frame.stamp_ns, deletions=deletions, entities=entities, step=frame.step
        )


def _box(camera: str, observation: ObjectObservation, stamp: Time) -> SceneEntity:
    x, y, z = observation.pose.position
    qx, qy, qz, qw = observation.pose.orientation
    edge = max(MIN_EDGE_M, SIGMAS * observation.position_sigma_m)
    r, g, b, a = DETECTION_RGBA
    cube = CubePrimitive(
        pose=ScenePose(
            position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw)
        ),
        size=Vector3(x=edge, y=edge, z=edge),
        color=Color(r=r, g=g, b=b, a=a),
    )
    metadata = (
        KeyValuePair(key="marker_id", value=str(observation.marker_id)),
        KeyValuePair(key="sigma_mm", value=f"{observation.position_sigma_m * 1000:.1f}"),
    )
    return SceneEntity(
        timestamp=stamp,
        frame_id=WORLD_FRAME,
        id=detection_id(camera, observation.object),
        frame_locked=False,
        metadata=metadata,
        cubes=(cube,),
    )
