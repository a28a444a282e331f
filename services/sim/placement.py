"""Where an object goes on a piece of furniture: a free spot of its region.

A spot is a point on the region's floor where the object's footprint fits inside the
region and keeps `GAP_M` from every other object. Candidates lie on a grid of `GRID_M`;
the one nearest a preferred point wins (for the robot: where its arm reaches from the
dock; for a person: the same, so a moved object is where the robot would look), with
ties broken by grid order, so the choice is deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from services.sim.world import object_half_width_m
from services.world.scene import Pose2D, Scene, SceneObject

GRID_M = 0.02
GAP_M = 0.03
REACH_M = 0.7  # from the base's centre, straight ahead


def reach_point(dock: Pose2D) -> tuple[float, float]:
    return dock.x_m + REACH_M * math.cos(dock.yaw_rad), dock.y_m + REACH_M * math.sin(dock.yaw_rad)


def free_spot(
    scene: Scene,
    furniture: str,
    obj: SceneObject,
    others: Sequence[Sequence[float]],
    near: tuple[float, float],
) -> tuple[float, float, float] | None:
    """A free spot (x, y, floor z) for `obj` on `furniture`, nearest `near`; None if the
    region is full. `others` are the positions of the other objects in the world."""
    region = scene.region(furniture)
    radius = object_half_width_m(obj)
    lo = np.asarray(region.min_m[:2]) + radius
    hi = np.asarray(region.max_m[:2]) - radius
    if np.any(lo > hi):
        return None
    xs = np.arange(lo[0], hi[0] + 1e-9, GRID_M)
    ys = np.arange(lo[1], hi[1] + 1e-9, GRID_M)
    best: tuple[float, float] | None = None
    best_distance = math.inf
    for x in xs:
        for y in ys:
            if any(
                math.hypot(x - p[0], y - p[1]) < 2 * radius + GAP_M
                and region.min_m[2] - 0.05 <= p[2] <= region.max_m[2]
                for p in others
            ):
                continue
            distance = math.hypot(x - near[0], y - near[1])
            if distance < best_distance - 1e-12:
                best, best_distance = (float(x), float(y)), distance
    return None if best is None else (best[0], best[1], region.min_m[2])
