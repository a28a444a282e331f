"""Object observations: world-frame poses of detected markers."""

from __future__ import annotations

from schemas.base import Message, Topic
from schemas.camera import Pose
from schemas.scene3d import SceneUpdate


class ObjectObservation(Message, frozen=True, kw_only=True):
    object: str  # the scene's object name for the marker id
    marker_id: int
    pose: Pose  # world frame
    position_sigma_m: float  # 1-sigma position uncertainty
    reprojection_error_px: float = 0.0


class ObjectObservations(Message, frozen=True, kw_only=True):
    """Everything one frame showed; an object absent here was not seen in that frame.
    `in_view` names the bases (furniture) whose whole surface lies inside the frame: an
    object believed on one of them and absent here was not seen where it should be
    visible (unless something in front hid it)."""

    camera: str
    step: int
    objects: tuple[ObjectObservation, ...] = ()
    in_view: tuple[str, ...] = ()


PERCEPTION_OBJECTS: Topic[ObjectObservations, None] = Topic(
    "perception/objects",
    ObjectObservations,
    doc="world-frame object poses from markers, with uncertainty",
)
PERCEPTION_SCENE: Topic[SceneUpdate, None] = Topic(
    "perception/scene",
    SceneUpdate,
    doc="each frame's detections as boxes in the world frame (for viewers; never decided on)",
)
