"""Motion plans of the base and the arm: pure functions of poses, no SAPIEN.

The base drives like a differential-drive robot although its joints are holonomic: per
leg it turns to face the next waypoint, drives straight, and at the end turns to the
goal's yaw. Between rooms the route passes through the doorway the two rooms share
(a point in front of it on each side), so the base never cuts through a wall. The arm
moves in joint space, each joint linearly, all arriving together at the slowest joint's
speed limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from services.sim.geometry import wrap_angle
from services.world.scene import Pose2D, Scene, shared_wall

DOOR_CLEARANCE_M = 0.7  # waypoints this far in front of a doorway, on each side
BASE_SPEED_M_S = 0.6
BASE_TURN_RAD_S = 1.2
ARM_SPEED_RAD_S = 1.0


class NoRoute(Exception):
    """No way from where the robot is to where it should go; the message says why."""


@dataclass(frozen=True)
class Waypoint:
    x_m: float
    y_m: float
    yaw_rad: float | None = None  # None: face the direction of travel


def route(scene: Scene, start: Pose2D, goal: Pose2D) -> list[Waypoint]:
    """Waypoints from `start` to `goal` (the last one with the goal's yaw)."""
    here = scene.room_of(start.x_m, start.y_m)
    there = scene.room_of(goal.x_m, goal.y_m)
    if there is None:
        raise NoRoute(f"({goal.x_m:.2f}, {goal.y_m:.2f}) lies in no room")
    final = Waypoint(goal.x_m, goal.y_m, goal.yaw_rad)
    if here is None or here.name == there.name:
        return [final]
    door = next((d for d in scene.spec.doorways if set(d.rooms) == {here.name, there.name}), None)
    wall = shared_wall(here, there)
    if door is None or wall is None:
        raise NoRoute(f"no doorway between {here.name} and {there.name}")
    axis, _ = wall
    inward = 1.0 if (there.min_m[axis] + there.max_m[axis]) / 2 > door.center_m[axis] else -1.0
    before, after = list(door.center_m), list(door.center_m)
    before[axis] -= inward * DOOR_CLEARANCE_M
    after[axis] += inward * DOOR_CLEARANCE_M
    return [Waypoint(before[0], before[1]), Waypoint(after[0], after[1]), final]


def entry_pose(scene: Scene, room: str, coming_from: str) -> Pose2D:
    """Where the base stops after driving into `room` from `coming_from`: in front of
    their doorway, facing into the room."""
    rooms = {r.name: r for r in scene.spec.rooms}
    door = next((d for d in scene.spec.doorways if set(d.rooms) == {room, coming_from}), None)
    wall = (
        shared_wall(rooms[coming_from], rooms[room])
        if room in rooms and coming_from in rooms
        else None
    )
    if door is None or wall is None:
        raise NoRoute(f"no doorway between {coming_from} and {room}")
    axis, _ = wall
    target = rooms[room]
    inward = 1.0 if (target.min_m[axis] + target.max_m[axis]) / 2 > door.center_m[axis] else -1.0
    point = list(door.center_m)
    point[axis] += inward * DOOR_CLEARANCE_M
    yaw = (
        (0.0 if inward > 0 else math.pi)
        if axis == 0
        else (math.pi / 2 if inward > 0 else -math.pi / 2)
    )
    return Pose2D(x_m=point[0], y_m=point[1], yaw_rad=yaw)


def base_trajectory(start: Pose2D, waypoints: list[Waypoint], dt_s: float) -> list[Pose2D]:
    """Base targets, one per step: turn, drive, (turn) per leg, at the speed limits."""
    targets: list[Pose2D] = []
    x, y, yaw = start.x_m, start.y_m, start.yaw_rad
    for waypoint in waypoints:
        dx, dy = waypoint.x_m - x, waypoint.y_m - y
        distance = math.hypot(dx, dy)
        if distance > 0.02:
            heading = math.atan2(dy, dx)
            # Drive backwards if the goal's yaw points away from the travel direction:
            # backing out of a dock is shorter than turning twice.
            if waypoint.yaw_rad is not None and abs(wrap_angle(heading - waypoint.yaw_rad)) > 2.0:
                heading = wrap_angle(heading + math.pi)
            yaw = _turn(targets, x, y, yaw, heading, dt_s)
            steps = max(1, math.ceil(distance / (BASE_SPEED_M_S * dt_s)))
            for k in range(1, steps + 1):
                s = _smooth(k / steps)
                targets.append(Pose2D(x_m=x + s * dx, y_m=y + s * dy, yaw_rad=yaw))
            x, y = waypoint.x_m, waypoint.y_m
        if waypoint.yaw_rad is not None:
            yaw = _turn(targets, x, y, yaw, waypoint.yaw_rad, dt_s)
    return targets


def _turn(targets: list[Pose2D], x: float, y: float, yaw: float, to: float, dt_s: float) -> float:
    delta = wrap_angle(to - yaw)
    steps = math.ceil(abs(delta) / (BASE_TURN_RAD_S * dt_s))
    for k in range(1, steps + 1):
        targets.append(Pose2D(x_m=x, y_m=y, yaw_rad=yaw + _smooth(k / steps) * delta))
    return yaw + delta  # unwrapped: the yaw joint is continuous


def arm_trajectory(start: np.ndarray, goal: np.ndarray, dt_s: float) -> list[np.ndarray]:
    """Joint targets, one per step, from `start` to `goal`."""
    travel = float(np.max(np.abs(goal - start))) if len(goal) else 0.0
    steps = max(1, math.ceil(travel / (ARM_SPEED_RAD_S * dt_s)))
    return [start + _smooth(k / steps) * (goal - start) for k in range(1, steps + 1)]


def _smooth(s: float) -> float:
    """Smoothstep: zero velocity at both ends, so the drives are not jerked."""
    return s * s * (3 - 2 * s)
