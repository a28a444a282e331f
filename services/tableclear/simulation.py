"""The symbolic-geometric robot: primitives change the table's geometry, no rendering.

A primitive that cannot happen in the world as it is (the cup is not where the hand
goes, a cup stands in the corridor, the place pose is taken or out of reach) fails and
changes nothing but the motion cost, which is spent whatever the outcome. A scheduled
perturbation happens right after the first successful grasp, while a cup is in the hand.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from services.tableclear.world import Point, TableWorld, arm_cost, base_cost

POSE_TOLERANCE_M = 0.02  # a grasp finds its cup within this distance of the planned pose
TRAY_SHIFT_M = (-0.02, 0.08)


@dataclass(frozen=True, slots=True)
class MoveBase:
    station: int


@dataclass(frozen=True, slots=True)
class Pick:
    cup: str
    at: Point


@dataclass(frozen=True, slots=True)
class Place:
    cup: str
    at: Point


Primitive = MoveBase | Pick | Place


class Perturbation(enum.Enum):
    NONE = "none"
    CUP_MOVED = "cup_moved"  # a cup still on the table moves elsewhere in the start region
    CUP_REMOVED = "cup_removed"  # a cup still on the table is taken away
    CUP_ADDED = "cup_added"  # a new cup appears in the start region
    CUP_ON_TRAY = "cup_on_tray"  # someone else puts a cup still on the table onto the tray
    TRAY_MOVED = "tray_moved"  # the tray slides, with the cups on it
    GRASP_FAILS = "grasp_fails"  # the first grasp closes on nothing


@dataclass(frozen=True, slots=True)
class Outcome:
    ok: bool
    reason: str = ""


class TableSim:
    def __init__(self, world: TableWorld, perturbation: Perturbation = Perturbation.NONE) -> None:
        self.world = world
        self.perturbation = perturbation
        self.base_cost = 0.0
        self.arm_cost = 0.0
        self.executed = 0
        self._grasp_fail_pending = perturbation is Perturbation.GRASP_FAILS
        self._perturbed = perturbation in (Perturbation.NONE, Perturbation.GRASP_FAILS)

    def execute(self, primitive: Primitive) -> Outcome:
        self.executed += 1
        world, scene = self.world, self.world.scene
        match primitive:
            case MoveBase(station):
                if not 0 <= station < len(scene.robot.stations_y_m):
                    return Outcome(False, f"no station {station}")
                self.base_cost += base_cost(scene, world.station, station)
                self.world = world.with_changes(station=station)
                return Outcome(True)
            case Pick(cup, at):
                self.arm_cost += arm_cost(scene, world.ee, at)
                self.world = world = world.with_changes(ee=at)
                failure = self._pick_failure(cup, at)
                if failure:
                    return Outcome(False, failure)
                cups = {name: pose for name, pose in world.cups.items() if name != cup}
                self.world = world.with_changes(cups=cups, held=cup)
                self._perturb()
                return Outcome(True)
            case Place(cup, at):
                self.arm_cost += arm_cost(scene, world.ee, at)
                self.world = world = world.with_changes(ee=at)
                failure = self._place_failure(cup, at)
                if failure:
                    return Outcome(False, failure)
                self.world = world.with_changes(cups={**world.cups, cup: at}, held=None)
                return Outcome(True)

    def _pick_failure(self, cup: str, at: Point) -> str:
        world = self.world
        if world.held is not None:
            return f"the hand holds {world.held}"
        if not world.reaches(world.station, at):
            return f"{at} is out of reach of station {world.station}"
        pose = world.cups.get(cup)
        if pose is None or math.dist(pose, at) > POSE_TOLERANCE_M:
            return f"{cup} is not at {at}"
        if blockers := world.occupants(world.corridor(at), frozenset({cup})):
            return f"{', '.join(blockers)} block the grasp of {cup}"
        if self._grasp_fail_pending:
            self._grasp_fail_pending = False
            return f"the grasp of {cup} closed on nothing"
        return ""

    def _place_failure(self, cup: str, at: Point) -> str:
        world = self.world
        if world.held != cup:
            return f"the hand does not hold {cup}"
        if not world.reaches(world.station, at):
            return f"{at} is out of reach of station {world.station}"
        if not world.free_at(at):
            return f"no room for {cup} at {at}"
        if blockers := world.occupants(world.corridor(at)):
            return f"{', '.join(blockers)} block the place at {at}"
        return ""

    def _perturb(self) -> None:
        if self._perturbed:
            return
        self._perturbed = True
        world = self.world
        waiting = sorted(name for name in world.cups if not world.on_tray(name))
        match self.perturbation:
            case Perturbation.CUP_MOVED if waiting:
                victim = waiting[-1]
                others = frozenset({victim})
                pose = free_start_pose(world, others)
                if pose is not None:
                    self.world = world.with_changes(cups={**world.cups, victim: pose})
            case Perturbation.CUP_REMOVED if waiting:
                cups = {name: pose for name, pose in world.cups.items() if name != waiting[-1]}
                self.world = world.with_changes(cups=cups)
            case Perturbation.CUP_ADDED:
                pose = free_start_pose(world, frozenset())
                if pose is not None:
                    self.world = world.with_changes(cups={**world.cups, "cup-added": pose})
            case Perturbation.CUP_ON_TRAY if waiting:
                slot = world.next_slot()
                if slot is not None:
                    cups = {**world.cups, waiting[-1]: world.slots()[slot]}
                    self.world = world.with_changes(cups=cups)
            case Perturbation.TRAY_MOVED:
                dx, dy = TRAY_SHIFT_M
                cups = {
                    name: (pose[0] + dx, pose[1] + dy) if world.on_tray(name) else pose
                    for name, pose in world.cups.items()
                }
                self.world = world.with_changes(cups=cups, tray=world.tray.shifted(dx, dy))
            case _:
                pass


def free_start_pose(world: TableWorld, ignore: frozenset[str]) -> Point | None:
    """The free pose of the start region farthest from the robot (then rightmost):
    a cup put there is likely to stand behind others."""
    region, radius = world.scene.start_region, world.scene.cup_radius_m
    step = 0.05
    x = region.max_x - radius - 0.01
    while x >= region.min_x + radius:
        y = region.min_y + radius + 0.01
        while y <= region.max_y - radius:
            if world.free_at((x, y), ignore) and region.contains_disc(x, y, radius):
                return (round(x, 4), round(y, 4))
            y += step
        x -= step
    return None
