"""Pose arithmetic the simulation needs, on sapien.Pose (quaternions are w, x, y, z)."""

from __future__ import annotations

import math

import numpy as np
import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import Pose as WirePose


def yaw_quat(yaw_rad: float) -> list[float]:
    return [math.cos(yaw_rad / 2), 0.0, 0.0, math.sin(yaw_rad / 2)]


def rpy_quat(roll: float, pitch: float, yaw: float) -> list[float]:
    """R = Rz(yaw) Ry(pitch) Rx(roll) as a (w, x, y, z) quaternion."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]


def look_at(
    position: tuple[float, float, float], target: tuple[float, float, float]
) -> sapien.Pose:
    """The pose of a SAPIEN camera (x forward, y left, z up) at `position` facing
    `target`, with its up axis as close to world +z as possible."""
    eye = np.asarray(position, dtype=np.float64)
    forward = np.asarray(target, dtype=np.float64) - eye
    forward /= np.linalg.norm(forward)
    left = np.cross([0.0, 0.0, 1.0], forward)
    if np.linalg.norm(left) < 1e-9:  # looking straight down or up
        left = np.array([0.0, 1.0, 0.0])
    left /= np.linalg.norm(left)
    up = np.cross(forward, left)
    matrix = np.eye(4)
    matrix[:3, :3] = np.stack([forward, left, up], axis=1)
    matrix[:3, 3] = eye
    return sapien.Pose(matrix)


# SAPIEN's camera frame (x forward, y left, z up) to OpenCV's optical frame (z forward,
# x right, y down): the columns are the optical axes in SAPIEN's frame.
_OPTICAL = sapien.Pose(
    np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=np.float64)
)


def optical_pose(camera_pose: sapien.Pose) -> sapien.Pose:
    """World pose of the optical frame (OpenCV convention) of a camera at `camera_pose`."""
    return camera_pose * _OPTICAL


def to_wire(pose: sapien.Pose) -> WirePose:
    w, x, y, z = (float(v) for v in pose.q)
    px, py, pz = (float(v) for v in pose.p)
    return WirePose(position=(px, py, pz), orientation=(x, y, z, w))


def yaw_of(pose: sapien.Pose) -> float:
    w, x, y, z = (float(v) for v in pose.q)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def wrap_angle(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2 * math.pi) - math.pi
