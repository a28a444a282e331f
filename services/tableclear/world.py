"""The state of the table and the geometric predicates computed from it in the now."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from services.tableclear.scene import Rect, Scene

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class TableWorld:
    """Cups on the table (name -> centre); ``held`` is the cup in the hand, if any."""

    scene: Scene
    cups: dict[str, Point]
    tray: Rect
    station: int
    ee: Point
    held: str | None = None
    revision: int = field(default=0, compare=False)

    @staticmethod
    def initial(scene: Scene) -> TableWorld:
        return TableWorld(
            scene,
            {cup.name: (cup.x_m, cup.y_m) for cup in scene.cups},
            scene.tray,
            scene.robot.start_station,
            scene.robot.start_ee_m,
        )

    def with_changes(self, **changes: object) -> TableWorld:
        return replace(self, revision=self.revision + 1, **changes)  # type: ignore[arg-type]

    @property
    def base_y(self) -> float:
        return self.scene.robot.stations_y_m[self.station]

    def all_cups(self) -> tuple[str, ...]:
        """Every cup of the task: on the table or in the hand."""
        held = (self.held,) if self.held is not None else ()
        return tuple(sorted((*self.cups, *held)))

    def on_tray(self, name: str) -> bool:
        pose = self.cups.get(name)
        return pose is not None and self.tray.contains_disc(*pose, self.scene.cup_radius_m)

    def slots(self) -> tuple[Point, ...]:
        return self.scene.slots(self.tray)

    def corridor(self, target: Point) -> Rect:
        """The volume the hand sweeps to reach ``target`` along +x from the near edge."""
        half = self.scene.robot.hand_width_m / 2
        return Rect(self.scene.table.min_x - 1.0, target[1] - half, target[0], target[1] + half)

    def occupants(self, volume: Rect, ignore: frozenset[str] = frozenset()) -> tuple[str, ...]:
        """Cups on the table standing in the corridor ``volume``: their disc overlaps it
        and their centre is nearer the robot than its end (a cup beside the target but
        farther away is not in the hand's way; this also keeps blocking acyclic)."""
        return tuple(
            sorted(
                name
                for name, pose in self.cups.items()
                if name not in ignore and self.stands_in(volume, pose)
            )
        )

    def stands_in(self, volume: Rect, pose: Point) -> bool:
        """Whether a cup at ``pose`` would stand in the corridor ``volume``."""
        return pose[0] < volume.max_x and volume.overlaps_disc(*pose, self.scene.cup_radius_m)

    def grasp_blockers(self, name: str) -> tuple[str, ...]:
        pose = self.cups.get(name)
        if pose is None:
            return ()
        return self.occupants(self.corridor(pose), frozenset({name}))

    def free_at(self, point: Point, ignore: frozenset[str] = frozenset()) -> bool:
        """Room for a cup at ``point``: on the table, touching no other cup."""
        radius = self.scene.cup_radius_m
        if not self.scene.table.contains_disc(*point, radius):
            return False
        return all(
            math.dist(point, pose) >= 2 * radius
            for name, pose in self.cups.items()
            if name not in ignore
        )

    def next_slot(self) -> int | None:
        """The first slot, in filling order, that is free and reachable along a clear
        corridor: the slot a place chooses in the now."""
        for index, slot in enumerate(self.slots()):
            if self.free_at(slot) and not self.occupants(self.corridor(slot)):
                return index
        return None

    def reaches(self, station: int, point: Point) -> bool:
        robot = self.scene.robot
        return abs(robot.stations_y_m[station] - point[1]) <= robot.reach_m

    def stations_reaching(self, point: Point) -> tuple[int, ...]:
        """Stations from which the arm reaches ``point``, nearest to the base first."""
        stations = self.scene.robot.stations_y_m
        found = [s for s in range(len(stations)) if self.reaches(s, point)]
        return tuple(sorted(found, key=lambda s: (abs(stations[s] - self.base_y), s)))

    def cleared(self) -> bool:
        """The task's goal: every cup on the tray and the hand empty."""
        return self.held is None and all(self.on_tray(name) for name in self.cups)


def arm_cost(scene: Scene, start: Point, target: Point) -> float:
    """The hand's path in the table frame to ``target``, with the lift down and up."""
    return math.dist(start, target) + 2 * scene.robot.lift_m


def base_cost(scene: Scene, start: int, target: int) -> float:
    stations = scene.robot.stations_y_m
    return abs(stations[start] - stations[target])
