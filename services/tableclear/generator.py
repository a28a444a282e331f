"""Scenes of N cups where the order matters: about two thirds of the cups stand in pairs,
one right behind the other (the front cup blocks the grasp of the one behind), and the
tray is the seed's (20 slots) or, when N + 2 slots do not fit on it, the seed's extended
row by row towards the start region until they do: the slots fill in a fixed order, so
room is limited to N + 2 (a cup added during the run must still find room)."""

from __future__ import annotations

import math
import random

import msgspec

from services.tableclear.scene import CupPlacement, Rect, Scene, check_scene

SPARE_SLOTS = 2
_BEHIND_M = (0.13, 0.22)  # how far behind its blocker a blocked cup stands
_ATTEMPTS = 20_000


def generate_scene(base: Scene, cups: int, seed: int) -> Scene:
    """``base`` with ``cups`` generated cups (ValueError if they do not fit)."""
    rng = random.Random(seed)
    tray = _tray_for(base, cups + SPARE_SLOTS)
    region, radius = base.start_region, base.cup_radius_m
    poses: list[tuple[float, float]] = []

    def fits(x: float, y: float) -> bool:
        return region.contains_disc(x, y, radius + 0.005) and all(
            math.dist((x, y), p) >= 2 * radius + 0.02 for p in poses
        )

    pairs = cups // 3
    for _ in range(_ATTEMPTS):
        if len(poses) >= cups:
            break
        x = rng.uniform(region.min_x + radius, region.max_x - radius)
        y = rng.uniform(region.min_y + radius, region.max_y - radius)
        if len(poses) < 2 * pairs:
            behind = (x + rng.uniform(*_BEHIND_M), y + rng.uniform(-0.03, 0.03))
            if fits(x, y) and fits(*behind) and math.dist((x, y), behind) >= 2 * radius + 0.02:
                poses += [(x, y), behind]
        elif fits(x, y):
            poses.append((x, y))
    if len(poses) < cups:
        raise ValueError(f"{cups} cups do not fit in the start region {region}")
    placements = tuple(
        CupPlacement(f"cup{i + 1}", round(x, 4), round(y, 4))
        for i, (x, y) in enumerate(poses[:cups])
    )
    scene = msgspec.structs.replace(base, tray=tray, cups=placements)
    check_scene(scene, f"generated scene of {cups} cups (seed {seed})")
    return scene


def _tray_for(base: Scene, slots: int) -> Rect:
    """The seed's tray, extended towards the start region until it holds ``slots``."""
    tray = base.tray
    while len(base.slots(tray)) < slots:
        lower = tray.min_y - base.slot_pitch_m
        if lower < base.start_region.max_y:
            raise ValueError(
                f"no tray of {slots} slots fits between the start region and the table's edge"
            )
        tray = Rect(tray.min_x, lower, tray.max_x, tray.max_y)
    return tray
