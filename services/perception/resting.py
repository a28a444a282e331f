"""The resting prior: an object seen near one of the scene's surfaces stands on it.

A small tag's range is its weak measurement (its bearing is ~100x better: see
services/perception/uncertainty.py), so where the PnP estimate puts an object within
3 range-sigmas (+1 cm) of the height it would have standing upright on a surface, and
the viewing ray meets that height over the surface, the position is taken where the ray
meets it, and the orientation upright with the tag's heading. Anything else (carried,
tipped over, on the floor) keeps the PnP pose as measured.

Of IPPE's two candidates, the one that leaves the object most upright is taken when it
is within 30 degrees of upright (the ambiguity flips a small tag's tilt, not its
bearing); otherwise the one with the smaller reprojection error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from services.perception.catalogue import MarkedObject, Surface
from services.perception.marker_pose import MarkerPose
from services.perception.transforms import Matrix, inverse, rigid

UPRIGHT_COS = math.cos(math.radians(30.0))
RANGE_SIGMAS = 3.0
RANGE_SLACK_M = 0.01


@dataclass(frozen=True)
class Placed:
    world_from_object: Matrix
    surface: str  # the base it rests on; "" when not snapped
    reprojection_error_px: float
    range_m: float


def place(
    obj: MarkedObject,
    candidates: list[MarkerPose],
    world_from_camera: Matrix,
    surfaces: tuple[Surface, ...],
    range_sigma_m: float,
) -> Placed:
    """The object's world pose from its marker's candidate poses (best first, not empty)."""
    marker_from_object = inverse(obj.object_from_marker)
    posed = [(c, world_from_camera @ c.camera_from_marker @ marker_from_object) for c in candidates]
    upright = max(posed, key=lambda p: p[1][2, 2])
    chosen, world_from_object = upright if upright[1][2, 2] >= UPRIGHT_COS else posed[0]
    marker = world_from_camera @ chosen.camera_from_marker
    camera = world_from_camera[:3, 3]
    ray = marker[:3, 3] - camera
    distance = float(np.linalg.norm(ray))
    ray /= distance
    if world_from_object[2, 2] < UPRIGHT_COS or abs(ray[2]) < 1e-6:
        return Placed(world_from_object, "", chosen.reprojection_error_px, chosen.range_m)
    x_axis = world_from_object[:3, 0]
    yaw = math.atan2(x_axis[1], x_axis[0])
    heading = np.array(
        [[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0, 0, 1.0]]
    )
    offset = heading @ obj.object_from_marker[:3, 3]  # object origin -> marker centre
    best: tuple[float, Matrix, str] | None = None
    for surface in surfaces:
        marker_z = surface.z_m + obj.rest_height_m + offset[2]
        along = (marker_z - camera[2]) / ray[2]
        miss = abs(along - distance)
        if along <= 0 or miss > RANGE_SIGMAS * range_sigma_m + RANGE_SLACK_M:
            continue
        origin = camera + along * ray - offset
        if not surface.holds(float(origin[0]), float(origin[1]), obj.half_width_m):
            continue
        if best is None or miss < best[0]:
            best = (miss, rigid(heading, origin), surface.base)
    if best is None:
        return Placed(world_from_object, "", chosen.reprojection_error_px, chosen.range_m)
    return Placed(best[1], best[2], chosen.reprojection_error_px, chosen.range_m)
