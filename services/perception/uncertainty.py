"""A marker's position uncertainty from what the frame measured: the corners' RMS
reprojection error and the marker's range, through the pinhole model.

- Corner noise `sigma_px`: IPPE fits 6 pose parameters to 8 corner coordinates, so the
  RMS residual sees 2 of the 8 degrees of freedom: E[rms^2] = sigma^2 * 2 / 8, i.e.
  sigma ~ 2 * rms. A perfect fit (rms ~ 0) does not mean perfect corners, so sigma has a
  floor, `CORNER_FLOOR_PX`: the p50 corner error of AprilTag-refined corners measured
  against projected true corners on the scene's renders (0.2 px).
- Lateral (across the viewing ray): the centre is the mean of 4 corners, so
  sigma_lat = range * sigma_px / (2 f) per image axis.
- Range (along the ray): range = f s / w for a tag of edge s that looks w pixels wide,
  and w is a difference of corner positions: sigma_range = range^2 * sigma_px / (f s).
A position snapped to the surface the object rests on (services/perception/resting.py)
keeps the lateral part only, and the lever arm of the mount times the heading error of
a tag this wide (sigma_px / w radians, about each of the two corner pairs).
"""

from __future__ import annotations

import math

CORNER_FLOOR_PX = 0.2
# OpenCV's default contour corners (the detector's fallback): their range came out ~15 cm
# long at 2.4 m for a 6 cm tag, i.e. the tag ~1 px too narrow.
UNREFINED_FLOOR_PX = 1.0


def corner_sigma_px(reprojection_error_px: float, refined: bool = True) -> float:
    return max(2.0 * reprojection_error_px, CORNER_FLOOR_PX if refined else UNREFINED_FLOOR_PX)


def lateral_sigma_m(range_m: float, sigma_px: float, focal_px: float) -> float:
    return range_m * sigma_px / (2.0 * focal_px)


def range_sigma_m(range_m: float, sigma_px: float, focal_px: float, size_m: float) -> float:
    return range_m * range_m * sigma_px / (focal_px * size_m)


def free_sigma_m(range_m: float, sigma_px: float, focal_px: float, size_m: float) -> float:
    """1-sigma of the 3-D position of a marker seen on its own (no resting prior)."""
    lateral = lateral_sigma_m(range_m, sigma_px, focal_px)
    along = range_sigma_m(range_m, sigma_px, focal_px, size_m)
    return math.sqrt(2 * lateral * lateral + along * along)


def resting_sigma_m(
    range_m: float, sigma_px: float, focal_px: float, size_m: float, lever_m: float
) -> float:
    """1-sigma of an object's position snapped to its surface along the viewing ray."""
    lateral = lateral_sigma_m(range_m, sigma_px, focal_px)
    width_px = focal_px * size_m / range_m
    heading = lever_m * sigma_px / width_px
    return math.sqrt(2 * lateral * lateral + heading * heading)
