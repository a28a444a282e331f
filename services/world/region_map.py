"""Region maps: boxes of the world frame named after the base (furniture) they belong to.

An object whose marker lies in the box of `shelf1` is *on* `shelf1`, i.e. the fact
`(position obj shelf1)`. The knowledge base turns observed poses into placements with it
(services/kb/regions.py); the simulation places objects in it. It lives here, in the
shared layer, because both build it from the same scene file (`region_map_of`), so the
regions are written once.
"""

from __future__ import annotations

import msgspec

Vector = tuple[float, float, float]


class Region(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    base: str  # the PDDL object the region belongs to
    min_m: Vector
    max_m: Vector

    def contains(self, point: Vector, grow_m: float = 0.0) -> bool:
        return all(
            lo - grow_m <= p <= hi + grow_m
            for p, lo, hi in zip(point, self.min_m, self.max_m, strict=True)
        )


class RegionMap(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    regions: list[Region]
    fluent: str = "position"  # the object fluent a placement sets
    margin_m: float = 0.02
    confirm_frames: int = 3

    def region_of(self, base: str) -> Region | None:
        return next((r for r in self.regions if r.base == base), None)

    def entered(self, point: Vector) -> Region | None:
        """The region `point` lies well inside (shrunk by the margin), if any."""
        return next((r for r in self.regions if r.contains(point, -self.margin_m)), None)
