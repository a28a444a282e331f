"""Camera frames in Foxglove's well-known layouts, so viewers show them as they are."""

from __future__ import annotations

import msgspec

from schemas.base import Message, Topic


class Time(msgspec.Struct, frozen=True, kw_only=True):
    """Foxglove's `time` (seconds + nanoseconds)."""

    sec: int
    nsec: int

    @classmethod
    def from_ns(cls, stamp_ns: int) -> Time:
        return cls(sec=stamp_ns // 1_000_000_000, nsec=stamp_ns % 1_000_000_000)


class CompressedImage(Message, frozen=True, kw_only=True):
    """Foxglove's CompressedImage (`timestamp`, `frame_id`, `data`, `format`) plus our stamp.
    `data` is JPEG or PNG bytes (base64 in JSON, as Foxglove expects)."""

    timestamp: Time
    frame_id: str
    data: bytes
    format: str  # "jpeg" | "png"
    step: int = 0


class Pose(msgspec.Struct, frozen=True, kw_only=True):
    """Position in metres and orientation as a unit quaternion (x, y, z, w)."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


class CameraInfo(Message, frozen=True, kw_only=True):
    """Intrinsics (pinhole, row-major K) and the camera's pose in the world frame.
    The optical frame follows OpenCV: z forward, x right, y down."""

    frame_id: str
    width: int
    height: int
    k: tuple[float, float, float, float, float, float, float, float, float]
    distortion: tuple[float, ...] = ()
    world_from_camera: Pose


CAMERA_IMAGE: Topic[CompressedImage, None] = Topic(
    "sim/camera/*/image", CompressedImage, doc="compressed frame"
)
CAMERA_INFO: Topic[CameraInfo, None] = Topic(
    "sim/camera/*/info", CameraInfo, doc="intrinsics and extrinsics"
)
