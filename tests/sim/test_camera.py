"""The stationary cameras: JPEG frames every k steps of sim time, the AprilTag marker on
the cup rendered so that OpenCV decodes its id, intrinsics and extrinsics with them."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from services.sim.camera import CameraRig, Frame
from services.sim.truth import truth
from services.sim.world import SimWorld
from tests.sim.support import fetch_cup

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def rig() -> CameraRig:
    return CameraRig(fetch_cup().world, ["pantry"])


@pytest.fixture(scope="module")
def frame(rig: CameraRig) -> Frame:
    world: SimWorld = rig.world
    while not rig.due(world.step):  # 2 Hz at dt 0.01 s: every 50th step
        world.advance()
    frames = rig.render()
    assert len(frames) == 1
    return frames[0]


def test_frames_are_due_at_the_camera_rate(rig: CameraRig, frame: Frame) -> None:
    assert frame.step == 50 and frame.stamp_ns == 500_000_000
    assert [rig.due(s) for s in (50, 75, 100, 101)] == [True, False, True, False]


def test_the_frame_is_a_640x480_jpeg_showing_the_cups_tag(frame: Frame) -> None:
    image = cv2.imdecode(np.frombuffer(frame.jpeg, np.uint8), cv2.IMREAD_GRAYSCALE)
    assert image.shape == (480, 640)
    detector = cv2.aruco.ArucoDetector(
        cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    )
    _, ids, _ = detector.detectMarkers(image)
    assert ids is not None and ids.flatten().tolist() == [1]  # cup1's marker id


def test_the_tag_projects_where_the_ground_truth_puts_it(rig: CameraRig, frame: Frame) -> None:
    """The marker's true centre, projected with the published intrinsics and extrinsics,
    lands on the detected tag: CameraInfo is consistent with the rendered image."""
    image = cv2.imdecode(np.frombuffer(frame.jpeg, np.uint8), cv2.IMREAD_GRAYSCALE)
    detector = cv2.aruco.ArucoDetector(
        cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    )
    corners, _, _ = detector.detectMarkers(image)
    detected = corners[0].reshape(4, 2).mean(axis=0)
    cup = next(o.pose for o in truth(rig.world).objects if o.name == "cup1")
    mount = rig.world.scene.object("cup1").marker.mount.position_m
    marker_world = np.asarray(cup.position) + np.asarray(mount)  # the cup stands unrotated
    info = frame.info
    pose = info.world_from_camera
    x, y, z, w = pose.orientation
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    in_camera = rotation.T @ (marker_world - np.asarray(pose.position))
    k = np.asarray(info.k).reshape(3, 3)
    projected = (k @ in_camera)[:2] / in_camera[2]
    assert np.linalg.norm(projected - detected) < 3.0  # pixels
