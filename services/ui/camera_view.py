"""Where detected markers appear in a camera's image: the world-frame position of each
observation projected through the camera's pinhole model (`sim/camera/<name>/info`).

Rules
    - The camera's optical frame follows OpenCV (z forward, x right, y down);
      `world_from_camera` places it in the world, so a world point p is seen at
      p_c = R^T (p - t), and at pixel (fx x/z + cx, fy y/z + cy).
    - A point behind the camera, or outside the image, has no outline.
    - The outline is a square around the object's centre (the position perception
      reports), `OUTLINE_M` wide at the object's depth and at least `MIN_HALF_PX`: wide
      enough to frame its marker on whichever side the marker faces the camera. The
      scene's 6 cm tags sit 4.1 cm off the cups' axis, so a tag's corner is at most
      5.9 cm from the centre; 6.5 cm leaves room for the nearer corners' perspective
      (tests/ui/test_camera_outlines.py checks it on rendered frames).
"""

from __future__ import annotations

from typing import Any

from schemas.camera import CameraInfo, Pose
from schemas.perception import ObjectObservations

OUTLINE_M = 0.13
MIN_HALF_PX = 6.0


def rotation(pose: Pose) -> tuple[tuple[float, float, float], ...]:
    """The rotation matrix (rows) of the pose's unit quaternion (x, y, z, w)."""
    x, y, z, w = pose.orientation
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def project(
    info: CameraInfo, point: tuple[float, float, float]
) -> tuple[float, float, float] | None:
    """(u, v, depth) of a world point in the image, or None behind the camera or outside."""
    r = rotation(info.world_from_camera)
    d = [point[i] - info.world_from_camera.position[i] for i in range(3)]
    x, y, z = (sum(r[row][col] * d[row] for row in range(3)) for col in range(3))  # R^T d
    if z <= 1e-6:
        return None
    fx, _, cx, _, fy, cy, *_ = info.k
    u, v = fx * x / z + cx, fy * y / z + cy
    if not (0 <= u < info.width and 0 <= v < info.height):
        return None
    return u, v, z


def outlines(info: CameraInfo, seen: ObjectObservations) -> list[dict[str, Any]]:
    """One square per observation in view: the object, the marker id, the centre and
    half the side in pixels."""
    boxes = []
    for observation in seen.objects:
        at = project(info, observation.pose.position)
        if at is None:
            continue
        u, v, z = at
        half = max(MIN_HALF_PX, info.k[0] * OUTLINE_M / 2 / z)
        boxes.append(
            {
                "object": observation.object,
                "marker_id": observation.marker_id,
                "u": round(u, 1),
                "v": round(v, 1),
                "half": round(half, 1),
            }
        )
    return boxes
