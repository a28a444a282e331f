"""Rigid transforms as 4x4 matrices (numpy), and the wire's poses (quaternion x, y, z, w).

Frames used by perception:
- world: z up (the scene's frame);
- camera: OpenCV's optical frame, z forward, x right, y down (`CameraInfo.world_from_camera`);
- marker: OpenCV's marker frame as `solvePnP` sees the tag, origin at the black square's
  centre, x to the tag image's right, y to its top, z out of its face;
- mount: the scene's marker mount frame (services/world/scene.py `Marker`): the tag faces
  +x with its top towards +z, so the marker frame's axes are the mount's (+y, +z, +x).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from schemas.camera import Pose
from services.world.scene import Mount

Matrix = npt.NDArray[np.float64]

# Columns: the marker frame's axes in the mount frame.
MOUNT_FROM_MARKER_ROTATION: Matrix = np.array(
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype=np.float64
)


def rigid(rotation: Matrix, translation: Matrix) -> Matrix:
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = np.asarray(translation, dtype=np.float64).reshape(3)
    return matrix


def inverse(matrix: Matrix) -> Matrix:
    rotation = matrix[:3, :3]
    return rigid(rotation.T, -rotation.T @ matrix[:3, 3])


def quaternion_matrix(x: float, y: float, z: float, w: float) -> Matrix:
    """The rotation of a unit quaternion (normalised here, so a sloppy one still works)."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 0:
        raise ValueError(f"not a rotation: quaternion {(x, y, z, w)} has no length")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_quaternion(rotation: Matrix) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix, w >= 0 (Shepperd's method: stable for all)."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    if w < 0:
        x, y, z, w = -x, -y, -z, -w
    return (float(x), float(y), float(z), float(w))


def pose_matrix(pose: Pose) -> Matrix:
    return rigid(quaternion_matrix(*pose.orientation), np.asarray(pose.position))


def matrix_pose(matrix: Matrix) -> Pose:
    x, y, z = (float(v) for v in matrix[:3, 3])
    return Pose(position=(x, y, z), orientation=matrix_quaternion(matrix[:3, :3]))


def rpy_matrix(roll: float, pitch: float, yaw: float) -> Matrix:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the scene's convention."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    rotation: Matrix = rz @ ry @ rx
    return rotation


def object_from_marker(mount: Mount) -> Matrix:
    """Where the marker frame (OpenCV's) sits in the object's frame, from its mount."""
    mount_matrix = rigid(rpy_matrix(*mount.rpy_rad), np.asarray(mount.position_m))
    return mount_matrix @ rigid(MOUNT_FROM_MARKER_ROTATION, np.zeros(3))
