"""The table-clearing scene: table, start region, tray and its slots, cups, robot.

Table frame: x away from the robot (the robot stands at the near edge, x < table), y to
its left, metres. Every grasp and place approaches along +x, so a cup standing in front
of another (smaller x, overlapping in y) blocks its grasp, and a cup on a near tray slot
blocks the slots behind it in the same row.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import msgspec

from services.runtime.config import load_toml

SEED_SCENE = Path(__file__).resolve().parents[2] / "domains" / "tableclear" / "seed-scene.toml"


class Rect(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    min_x: float
    min_y: float
    max_x: float
    max_y: float

    def contains_disc(self, x: float, y: float, radius: float) -> bool:
        return (
            self.min_x + radius <= x <= self.max_x - radius
            and self.min_y + radius <= y <= self.max_y - radius
        )

    def overlaps_disc(self, x: float, y: float, radius: float) -> bool:
        dx = max(self.min_x - x, 0.0, x - self.max_x)
        dy = max(self.min_y - y, 0.0, y - self.max_y)
        return math.hypot(dx, dy) < radius

    def shifted(self, dx: float, dy: float) -> Rect:
        return Rect(self.min_x + dx, self.min_y + dy, self.max_x + dx, self.max_y + dy)


class CupPlacement(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    name: str
    x_m: float
    y_m: float


class RobotConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    """A base that slides along the table's near edge between stations (y), an arm
    reaching ``reach_m`` to either side of the base, lifting ``lift_m`` up and down
    at every grasp and place, and a hand ``hand_width_m`` wide."""

    stations_y_m: tuple[float, ...]
    start_station: int
    reach_m: float
    lift_m: float
    hand_width_m: float
    start_ee_m: tuple[float, float]


class Scene(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    table: Rect
    table_top_z_m: float
    start_region: Rect
    tray: Rect
    slot_pitch_m: float
    cup_radius_m: float
    cup_height_m: float
    robot: RobotConfig
    cups: tuple[CupPlacement, ...] = ()

    def slots(self, tray: Rect) -> tuple[tuple[float, float], ...]:
        """Place poses on ``tray`` in the order they are filled: farthest column first,
        so that placing never blocks a slot still to fill."""
        return _slots(self, tray)


@functools.lru_cache(maxsize=64)  # scenes and trays are immutable; planning asks often
def _slots(scene: Scene, tray: Rect) -> tuple[tuple[float, float], ...]:
    margin = scene.cup_radius_m + 0.01
    pitch = scene.slot_pitch_m
    columns = int((tray.max_x - tray.min_x - 2 * margin) // pitch) + 1
    rows = int((tray.max_y - tray.min_y - 2 * margin) // pitch) + 1
    return tuple(
        (tray.max_x - margin - c * pitch, tray.min_y + margin + r * pitch)
        for c in range(columns)
        for r in range(rows)
    )


def load_scene(path: Path) -> Scene:
    """The scene of a TOML file (domains/tableclear/seed-scene.toml), checked."""
    scene = load_toml(path, Scene)
    check_scene(scene, str(path))
    return scene


def check_scene(scene: Scene, source: str) -> None:
    """ValueError naming the cup or the setting that does not fit the table."""
    robot = scene.robot
    if not 0 <= robot.start_station < len(robot.stations_y_m):
        raise ValueError(
            f"{source}: robot.start_station {robot.start_station} is not a station index"
        )
    if not scene.table.contains_disc(
        (scene.tray.min_x + scene.tray.max_x) / 2, (scene.tray.min_y + scene.tray.max_y) / 2, 0.0
    ):
        raise ValueError(f"{source}: the tray {scene.tray} is not on the table {scene.table}")
    names: set[str] = set()
    for cup in scene.cups:
        if cup.name in names:
            raise ValueError(f"{source}: cup {cup.name!r} is given twice")
        names.add(cup.name)
        if not scene.table.contains_disc(cup.x_m, cup.y_m, scene.cup_radius_m):
            raise ValueError(
                f"{source}: cup {cup.name!r} at ({cup.x_m}, {cup.y_m}) is off the table"
            )


def seed_scene() -> Scene:
    return load_scene(SEED_SCENE)
