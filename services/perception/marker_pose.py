"""A square marker's pose in the camera frame from its four corners: `solvePnP` with
`SOLVEPNP_IPPE_SQUARE` (the infinitesimal-plane method for a square of known edge: exact
for four coplanar corners, no initial guess).

IPPE gives two candidate poses (a small planar target is ambiguous: the tag tilted
towards or away from the camera projects almost alike); `solvePnPGeneric` returns both
with their reprojection errors, best first, and the caller chooses (services/perception/
resting.py prefers the one that leaves the object upright).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from services.perception.transforms import Matrix, rigid


@dataclass(frozen=True)
class MarkerPose:
    camera_from_marker: Matrix
    reprojection_error_px: float  # RMS over the four corners

    @property
    def range_m(self) -> float:
        return float(np.linalg.norm(self.camera_from_marker[:3, 3]))


def square_points(size_m: float) -> npt.NDArray[np.float64]:
    """The corners in the marker frame, in OpenCV's detection order (IPPE_SQUARE's)."""
    h = size_m / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]], dtype=np.float64)


def estimate(
    corners: npt.NDArray[np.float64],
    size_m: float,
    k: npt.NDArray[np.float64],
    distortion: npt.NDArray[np.float64],
) -> list[MarkerPose]:
    """The candidate poses in front of the camera, the smallest reprojection error first
    (empty if OpenCV finds none)."""
    count, rvecs, tvecs, errors = cv2.solvePnPGeneric(
        square_points(size_m),
        corners.reshape(4, 1, 2),
        k,
        distortion,
        flags=cv2.SOLVEPNP_IPPE_SQUARE,
    )
    poses = []
    for i in range(count):
        translation = np.asarray(tvecs[i], dtype=np.float64).reshape(3)
        if translation[2] <= 0:
            continue
        rotation, _ = cv2.Rodrigues(np.asarray(rvecs[i], dtype=np.float64))
        poses.append(
            MarkerPose(
                camera_from_marker=rigid(np.asarray(rotation, dtype=np.float64), translation),
                reprojection_error_px=float(np.asarray(errors[i]).reshape(-1)[0]),
            )
        )
    return sorted(poses, key=lambda p: p.reprojection_error_px)
