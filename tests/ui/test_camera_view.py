"""Marker outlines: world points through the camera's pinhole model (on rendered frames
with real detections: test_camera_outlines.py)."""

from __future__ import annotations

import math

from schemas.camera import CameraInfo, Pose
from schemas.perception import ObjectObservation, ObjectObservations
from services.ui.camera_view import OUTLINE_M, outlines, project

K = (500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0)


def camera(pose: Pose) -> CameraInfo:
    return CameraInfo(frame_id="front", width=640, height=480, k=K, world_from_camera=pose)


def test_a_point_ahead_lands_where_the_pinhole_model_says() -> None:
    info = camera(Pose(position=(0.0, 0.0, 0.0)))
    assert project(info, (0.5, 0.25, 2.0)) == (445.0, 302.5, 2.0)
    assert project(info, (0.0, 0.0, -1.0)) is None  # behind the camera
    assert project(info, (5.0, 0.0, 1.0)) is None  # outside the image


def test_a_turned_camera_sees_along_its_own_axis() -> None:
    # Optical z along world +x: a quarter turn about world y.
    s = math.sin(math.pi / 4)
    info = camera(Pose(position=(1.0, 0.0, 0.0), orientation=(0.0, s, 0.0, s)))
    u, v, depth = project(info, (3.0, 0.0, 0.0)) or (0, 0, 0)
    assert (round(u, 6), round(v, 6), round(depth, 6)) == (320.0, 240.0, 2.0)


def test_outlines_frame_each_marker_in_view() -> None:
    info = camera(Pose(position=(0.0, 0.0, 0.0)))
    seen = ObjectObservations(
        camera="front",
        step=3,
        objects=(
            ObjectObservation(
                object="cup1",
                marker_id=1,
                pose=Pose(position=(0.5, 0.25, 2.0)),
                position_sigma_m=0.01,
            ),
            ObjectObservation(
                object="cup2",
                marker_id=2,
                pose=Pose(position=(0.0, 0.0, -2.0)),
                position_sigma_m=0.01,
            ),
        ),
    )
    assert outlines(info, seen) == [
        {
            "object": "cup1",
            "marker_id": 1,
            "u": 445.0,
            "v": 302.5,
            "half": round(500 * OUTLINE_M / 4, 1),
        }
    ]
