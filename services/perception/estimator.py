"""One camera frame to the objects it shows: detect the tags, estimate each marker's
pose, place its object in the world (resting prior), attach the uncertainty.

Pure: no bus, no clock. Unknown marker ids are returned for the caller to report; a
frame whose CameraInfo does not fit the image raises `BadFrame` naming what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from schemas.camera import CameraInfo
from schemas.perception import ObjectObservation
from services.perception.catalogue import Catalogue, Surface
from services.perception.marker_pose import estimate
from services.perception.markers import MarkerDetector
from services.perception.resting import place
from services.perception.transforms import Matrix, matrix_pose, pose_matrix
from services.perception.uncertainty import (
    corner_sigma_px,
    free_sigma_m,
    range_sigma_m,
    resting_sigma_m,
)


class BadFrame(ValueError):
    """A frame that cannot be used; the message names the camera and the bad value."""


@dataclass(frozen=True)
class FrameEstimate:
    objects: tuple[ObjectObservation, ...]
    unknown_ids: tuple[int, ...]  # markers seen that the scene does not name
    in_view: tuple[str, ...]  # bases whose whole surface the camera sees


@dataclass
class Estimator:
    catalogue: Catalogue
    detector: MarkerDetector = field(default_factory=MarkerDetector)

    def frame(self, camera: str, grey: npt.NDArray[np.uint8], info: CameraInfo) -> FrameEstimate:
        k, distortion, world_from_camera = _check(camera, grey, info)
        focal_px = float((k[0, 0] + k[1, 1]) / 2)
        found: list[ObjectObservation] = []
        unknown: list[int] = []
        for detection in self.detector.detect(grey):
            obj = self.catalogue.markers.get(detection.marker_id)
            if obj is None:
                unknown.append(detection.marker_id)
                continue
            candidates = estimate(detection.corners, obj.size_m, k, distortion)
            if not candidates:
                continue
            best = candidates[0]
            sigma_px = corner_sigma_px(best.reprojection_error_px, detection.refined)
            along = range_sigma_m(best.range_m, sigma_px, focal_px, obj.size_m)
            placed = place(obj, candidates, world_from_camera, self.catalogue.surfaces, along)
            if placed.surface:
                lever = float(np.linalg.norm(obj.object_from_marker[:3, 3]))
                sigma = resting_sigma_m(placed.range_m, sigma_px, focal_px, obj.size_m, lever)
            else:
                sigma = free_sigma_m(placed.range_m, sigma_px, focal_px, obj.size_m)
            found.append(
                ObjectObservation(
                    object=obj.name,
                    marker_id=obj.marker_id,
                    pose=matrix_pose(placed.world_from_object),
                    position_sigma_m=sigma,
                    reprojection_error_px=placed.reprojection_error_px,
                )
            )
        rest = max((m.rest_height_m for m in self.catalogue.markers.values()), default=0.0)
        return FrameEstimate(
            objects=tuple(sorted(found, key=lambda o: o.object)),
            unknown_ids=tuple(sorted(set(unknown))),
            in_view=in_view(self.catalogue.surfaces, k, world_from_camera, info, 2 * rest),
        )


def in_view(
    surfaces: tuple[Surface, ...],
    k: npt.NDArray[np.float64],
    world_from_camera: Matrix,
    info: CameraInfo,
    height_m: float,
) -> tuple[str, ...]:
    """The surfaces whose floor rectangle, and the box `height_m` above it, project
    wholly inside the image in front of the camera (occlusion is not modelled)."""
    camera_from_world = np.linalg.inv(world_from_camera)
    seen = []
    for surface in surfaces:
        (x0, y0), (x1, y1) = surface.min_xy, surface.max_xy
        corners = np.array(
            [
                [x, y, surface.z_m + dz, 1.0]
                for x in (x0, x1)
                for y in (y0, y1)
                for dz in (0.0, height_m)
            ]
        )
        local = (camera_from_world @ corners.T)[:3]
        if np.any(local[2] <= 0):
            continue
        pixels = (k @ local)[:2] / local[2]
        if np.all((pixels[0] >= 0) & (pixels[0] <= info.width)) and np.all(
            (pixels[1] >= 0) & (pixels[1] <= info.height)
        ):
            seen.append(surface.base)
    return tuple(sorted(seen))


def _check(
    camera: str, grey: npt.NDArray[np.uint8], info: CameraInfo
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], Matrix]:
    k = np.asarray(info.k, dtype=np.float64).reshape(3, 3)
    if not (np.all(np.isfinite(k)) and k[0, 0] > 0 and k[1, 1] > 0 and k[2, 2] == 1.0):
        raise BadFrame(f"camera {camera!r}: CameraInfo.k = {info.k} is not a pinhole matrix")
    if grey.shape != (info.height, info.width):
        raise BadFrame(
            f"camera {camera!r}: the image is {grey.shape[1]}x{grey.shape[0]}, "
            f"its CameraInfo says {info.width}x{info.height}"
        )
    if len(info.distortion) not in (0, 4, 5, 8, 12, 14):
        raise BadFrame(
            f"camera {camera!r}: CameraInfo.distortion has {len(info.distortion)} "
            "coefficients (OpenCV takes 4, 5, 8, 12 or 14)"
        )
    distortion = np.asarray(info.distortion or (0.0,) * 5, dtype=np.float64)
    try:
        world_from_camera = pose_matrix(info.world_from_camera)
    except ValueError as error:
        raise BadFrame(f"camera {camera!r}: CameraInfo.world_from_camera: {error}") from None
    if not np.all(np.isfinite(world_from_camera)):
        raise BadFrame(f"camera {camera!r}: CameraInfo.world_from_camera is not finite")
    return k, distortion, world_from_camera
