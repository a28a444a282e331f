"""From observed poses to placement facts, with hysteresis.

A region map (services/world/region_map.py, shared with the simulation, which builds it
from the scene file) names boxes of the world frame after the base they belong to: an
object whose marker lies in the box of `shelf1` is *on* `shelf1`, i.e. the fact
`(position obj shelf1)`.

Hysteresis, so that one noisy frame never flips a fact:
- an object stays in its current region while it is inside that box grown by `margin_m`;
- it enters another region only when inside that box shrunk by `margin_m`, in
  `confirm_frames` consecutive observations;
- an observation in no region (between furniture, carried) changes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from services.runtime.config import ConfigError, load_toml
from services.world.region_map import Region, RegionMap, Vector

__all__ = ["PlacementTracker", "Region", "RegionMap", "Vector", "load_region_map"]


def load_region_map(path: Path) -> RegionMap:
    region_map = load_toml(path, RegionMap)
    if region_map.confirm_frames < 1:
        raise ConfigError(f"{path}: confirm_frames must be >= 1, got {region_map.confirm_frames}")
    for region in region_map.regions:
        if any(lo > hi for lo, hi in zip(region.min_m, region.max_m, strict=True)):
            raise ConfigError(f"{path}: region {region.base!r} has min_m above max_m")
    return region_map


@dataclass
class _Track:
    base: str | None  # confirmed region
    candidate: str | None = None
    streak: int = 0


@dataclass
class PlacementTracker:
    """Per object, the confirmed region; `observe` says when it changes."""

    region_map: RegionMap
    _tracks: dict[str, _Track] = field(default_factory=dict)

    def believe(self, obj: str, base: str | None) -> None:
        """Take the knowledge base's placement of `obj`; a pending move of an object
        already believed there is kept."""
        track = self._tracks.get(obj)
        if track is None or track.base != base:
            self._tracks[obj] = _Track(base=base)

    def observe(self, obj: str, point: Vector) -> str | None:
        """Feed one observation; return the new base once a move is confirmed, else None."""
        track = self._tracks.setdefault(obj, _Track(base=None))
        current = self.region_map.region_of(track.base) if track.base else None
        if current is not None and current.contains(point, self.region_map.margin_m):
            track.candidate, track.streak = None, 0
            return None
        entered = self.region_map.entered(point)
        if entered is None:
            track.candidate, track.streak = None, 0
            return None
        if entered.base == track.candidate:
            track.streak += 1
        else:
            track.candidate, track.streak = entered.base, 1
        if track.streak < self.region_map.confirm_frames:
            return None
        track.base, track.candidate, track.streak = entered.base, None, 0
        return entered.base
