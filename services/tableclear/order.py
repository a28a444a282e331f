"""The seed's pick-order heuristics: which cup to take next, chosen by configuration.

Each gives a score per cup; the lowest score goes first (ties by name).
"""

from __future__ import annotations

import enum
import math

from services.tableclear.world import TableWorld


class PickOrder(enum.Enum):
    MIN_EE_DISTANCE = "min_ee_distance"  # nearest to the end effector
    MAX_OBJECT_DISTANCE = "max_object_distance"  # farthest from the other cups
    MIN_GOAL_DISTANCE = "min_goal_distance"  # nearest to the tray
    LARGEST_FREE_AREA = "largest_free_area"  # most room around it (cups and table edges)


def score(world: TableWorld, cup: str, order: PickOrder) -> float:
    pose = world.cups[cup]
    others = [p for name, p in world.cups.items() if name != cup]
    match order:
        case PickOrder.MIN_EE_DISTANCE:
            return math.dist(world.ee, pose)
        case PickOrder.MAX_OBJECT_DISTANCE:
            return -min((math.dist(pose, p) for p in others), default=math.inf)
        case PickOrder.MIN_GOAL_DISTANCE:
            tray = world.tray
            return math.dist(pose, ((tray.min_x + tray.max_x) / 2, (tray.min_y + tray.max_y) / 2))
        case PickOrder.LARGEST_FREE_AREA:
            table = world.scene.table
            edge = min(
                pose[0] - table.min_x,
                table.max_x - pose[0],
                pose[1] - table.min_y,
                table.max_y - pose[1],
            )
            nearest = min((math.dist(pose, p) for p in others), default=math.inf)
            return -min(edge, nearest - world.scene.cup_radius_m)


def ranked(world: TableWorld, cups: list[str] | tuple[str, ...], order: PickOrder) -> list[str]:
    return sorted(cups, key=lambda cup: (score(world, cup, order), cup))
