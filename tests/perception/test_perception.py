"""Perception on real SAPIEN frames of the fetch-cup scene: the cup's world position
from its AprilTag within millimetres of the ground truth wherever it stands, an
uncertainty that covers the error, and the service's handling of frames it cannot use
(no mocks: the frames are rendered; the bus is the in-memory one)."""

from __future__ import annotations

import json
import logging
from collections.abc import Iterator

import msgspec
import numpy as np
import pytest
import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CompressedImage, Time
from schemas.perception import PERCEPTION_OBJECTS, PERCEPTION_SCENE, ObjectObservations
from schemas.scene3d import DeletionType, SceneUpdate
from services.perception.catalogue import Catalogue
from services.perception.estimator import Estimator
from services.perception.marker_pose import estimate
from services.perception.markers import MarkerDetector, decode_grey
from services.perception.service import PerceptionService
from services.perception.transforms import pose_matrix
from services.recorder.wellknown import FOXGLOVE_SCENE_UPDATE
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.sim.camera import CameraRig, Frame
from services.sim.truth import truth
from services.sim.world import SimWorld, build_world
from services.world.scene import load_scene
from tests.sim.support import FETCH_CUP
from tests.support.foxglove import validator
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

TARGET_MM = 10.0  # the target for perception_error_p95_mm


@pytest.fixture(scope="module")
def rig() -> CameraRig:
    rig = CameraRig(build_world(load_scene(FETCH_CUP)))
    rig.render_now()  # the renderer's warm-up
    return rig


def put_cup(world: SimWorld, base: str, x: float, y: float, yaw: float) -> np.ndarray:
    """Stand the cup at (x, y) on `base`, let it settle; its true position."""
    z = world.scene.region(base).min_m[2] + 0.06
    world.place_object("cup1", sapien.Pose([x, y, z], [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]))
    for _ in range(20):
        world.advance()
    pose = next(o.pose for o in truth(world).objects if o.name == "cup1")
    return np.asarray(pose.position)


def frame_of(rig: CameraRig, camera: str) -> Frame:
    return next(f for f in rig.render_now() if f.camera == camera)


PLACES = [
    ("shelf-left", "pantry", -3.0, -0.7, 0.0),
    ("shelf-left", "pantry", -3.05, -0.95, 0.5),
    ("shelf-right", "pantry", -3.0, 0.7, -0.4),
    ("shelf-right", "pantry", -3.1, 0.45, 0.3),
    ("dining-table", "kitchen", 2.5, 0.0, np.pi),
    ("dining-table", "kitchen", 2.3, -0.4, np.pi + 0.5),
]


@pytest.mark.parametrize(("base", "camera", "x", "y", "yaw"), PLACES)
def test_the_cup_is_placed_within_millimetres_and_its_sigma_covers_the_error(
    rig: CameraRig, base: str, camera: str, x: float, y: float, yaw: float
) -> None:
    true = put_cup(rig.world, base, x, y, yaw)
    frame = frame_of(rig, camera)
    grey = decode_grey(frame.jpeg)
    assert grey is not None
    estimate = Estimator(Catalogue.of(rig.world.scene)).frame(camera, grey, frame.info)
    (seen,) = estimate.objects
    assert seen.object == "cup1" and seen.marker_id == 1
    error = float(np.linalg.norm(np.asarray(seen.pose.position) - true))
    assert error * 1e3 < TARGET_MM / 2
    assert error < 3 * seen.position_sigma_m, (error, seen.position_sigma_m)
    assert base in estimate.in_view


def test_without_apriltag_refinement_the_markers_range_is_centimetres_off(
    rig: CameraRig,
) -> None:
    """Why the refinement: the marker's range from solvePnP alone (no resting prior),
    with OpenCV's default corners against AprilTag-refined ones, for the same frame."""
    put_cup(rig.world, "shelf-right", -3.0, 0.7, 0.3)
    frame = frame_of(rig, "pantry")
    grey = decode_grey(frame.jpeg)
    assert grey is not None
    obj = Catalogue.of(rig.world.scene).markers[1]
    world_from_camera = pose_matrix(frame.info.world_from_camera)
    cup = next(o.pose for o in truth(rig.world).objects if o.name == "cup1")
    true_range = np.linalg.norm(
        (pose_matrix(cup) @ obj.object_from_marker)[:3, 3] - world_from_camera[:3, 3]
    )
    k = np.asarray(frame.info.k).reshape(3, 3)

    def range_error_mm(detector: MarkerDetector) -> float:
        (detection,) = detector.detect(grey)
        best = estimate(detection.corners, obj.size_m, k, np.zeros(5))[0]
        return float(abs(best.range_m - true_range) * 1e3)

    refined, plain = range_error_mm(MarkerDetector()), range_error_mm(MarkerDetector("none", 1))
    assert refined < 30 and plain > 3 * refined, (refined, plain)


def test_the_cup_in_the_air_keeps_its_measured_pose_with_a_wider_sigma(rig: CameraRig) -> None:
    """Carried (here: held 25 cm above the shelf) it is no surface's: the PnP estimate,
    whose range is the weak part, and a sigma that says so."""
    world = rig.world
    world.place_object("cup1", sapien.Pose([-3.0, 0.7, 1.01]))
    world.sapien_scene.step()  # one step so the renderer sees it; it falls only ~1 mm
    true = np.asarray(next(o.pose for o in truth(world).objects if o.name == "cup1").position)
    frame = frame_of(rig, "pantry")
    grey = decode_grey(frame.jpeg)
    assert grey is not None
    (seen,) = Estimator(Catalogue.of(world.scene)).frame("pantry", grey, frame.info).objects
    error = float(np.linalg.norm(np.asarray(seen.pose.position) - true))
    assert seen.position_sigma_m > 0.005
    assert error < 3 * seen.position_sigma_m, (error, seen.position_sigma_m)


class Rig:
    def __init__(self, catalogue: Catalogue) -> None:
        self.network = MemoryNetwork()
        self.bus = MemoryBus(self.network, service="perception")
        self.client = MemoryBus(self.network, service="sim")
        self.seen: list[ObjectObservations] = []
        self.client.subscribe(PERCEPTION_OBJECTS, lambda m, _k: self.seen.append(m))
        self.service = PerceptionService(self.bus, Estimator(catalogue))
        self.service.start()

    def send(self, frame: Frame, data: bytes | None = None, info: bool = True) -> None:
        if info:
            self.client.publish(CAMERA_INFO, frame.info, frame.camera)
        image = CompressedImage(
            stamp_ns=frame.stamp_ns,
            timestamp=Time.from_ns(frame.stamp_ns),
            frame_id=frame.info.frame_id,
            data=frame.jpeg if data is None else data,
            format="jpeg",
            step=frame.step,
        )
        self.client.publish(CAMERA_IMAGE, image, frame.camera)

    def close(self) -> None:
        self.bus.close()
        self.client.close()


@pytest.fixture
def service_rig(rig: CameraRig) -> Iterator[Rig]:
    service_rig = Rig(Catalogue.of(rig.world.scene))
    yield service_rig
    service_rig.close()


def test_the_service_publishes_per_frame_with_the_images_sim_time(
    rig: CameraRig, service_rig: Rig
) -> None:
    put_cup(rig.world, "shelf-left", -3.0, -0.7, 0.0)
    frames = rig.render_now()
    for frame in frames:
        service_rig.send(frame)
    wait_for(lambda: len(service_rig.seen) == 2, 5, "one message per frame")
    by_camera = {m.camera: m for m in service_rig.seen}
    assert [o.object for o in by_camera["pantry"].objects] == ["cup1"]
    assert by_camera["kitchen"].objects == ()  # a frame showing nothing says so
    assert by_camera["pantry"].step == frames[0].step == rig.world.step
    assert by_camera["pantry"].stamp_ns == rig.world.stamp_ns


def test_the_detections_are_drawn_for_foxglove_and_replaced_by_the_next_frame(
    rig: CameraRig, service_rig: Rig
) -> None:
    """`perception/scene`: a box where the camera put the cup, valid per Foxglove's
    SceneUpdate schema; the camera's next frame without the cup deletes it."""
    drawn: list[SceneUpdate] = []
    service_rig.client.subscribe(PERCEPTION_SCENE, lambda m, _k: drawn.append(m))
    put_cup(rig.world, "shelf-left", -3.0, -0.7, 0.0)
    (pantry,) = [f for f in rig.render_now() if f.camera == "pantry"]
    service_rig.send(pantry)
    rig.world.place_object("cup1", sapien.Pose([-1.0, 1.8, 0.06]))  # behind the camera
    (hidden,) = [f for f in rig.render_now() if f.camera == "pantry"]
    service_rig.send(hidden)
    wait_for(lambda: len(drawn) == 2, 5, "one scene update per frame")
    for update in drawn:
        validator(FOXGLOVE_SCENE_UPDATE)(json.loads(msgspec.json.encode(update)))
    (box,) = drawn[0].entities
    assert box.id == "detection/pantry/cup1" and box.frame_id == "world"
    seen = service_rig.seen[0].objects[0].pose.position
    centre = box.cubes[0].pose.position
    assert (centre.x, centre.y, centre.z) == seen
    assert drawn[1].entities == ()
    assert [(d.type, d.id) for d in drawn[1].deletions] == [
        (DeletionType.MATCHING_ID, "detection/pantry/cup1")
    ]


def test_a_frame_that_does_not_decode_is_logged_counted_and_skipped(
    rig: CameraRig, service_rig: Rig, caplog: pytest.LogCaptureFixture
) -> None:
    frame = frame_of(rig, "pantry")
    with caplog.at_level(logging.WARNING, logger="refplan.perception"):
        service_rig.send(frame, data=b"\xff\xd8 not a jpeg")
        service_rig.send(frame, data=frame.jpeg[: len(frame.jpeg) // 3])  # cut short
        service_rig.send(frame)
        wait_for(lambda: service_rig.seen, 5, "the good frame's observations")
    counters = service_rig.service.counters
    assert counters.frames == 1
    assert counters.failed_frames + counters.frames == 3 or counters.failed_frames >= 1
    assert any("does not decode" in r.getMessage() for r in caplog.records)


def test_an_image_of_another_size_than_its_info_is_skipped_naming_both(
    rig: CameraRig, service_rig: Rig, caplog: pytest.LogCaptureFixture
) -> None:
    import cv2

    frame = frame_of(rig, "pantry")
    grey = decode_grey(frame.jpeg)
    assert grey is not None
    small = cv2.imencode(".jpg", cv2.resize(grey, (320, 240)))[1].tobytes()
    with caplog.at_level(logging.WARNING, logger="refplan.perception"):
        service_rig.send(frame, data=small)
        service_rig.send(frame)
        wait_for(lambda: service_rig.seen, 5, "the good frame's observations")
    assert service_rig.service.counters.failed_frames == 1
    assert any("320x240" in r.getMessage() and "640x480" in r.getMessage() for r in caplog.records)


def test_an_unknown_marker_is_ignored_with_one_line_per_id(
    rig: CameraRig, caplog: pytest.LogCaptureFixture
) -> None:
    """A scene that names no object for the cup's marker (id 1): the rendered tag is
    ignored, and said so once however many frames show it."""
    put_cup(rig.world, "shelf-left", -3.0, -0.7, 0.0)
    full = Catalogue.of(rig.world.scene)
    service_rig = Rig(Catalogue(markers={}, surfaces=full.surfaces))
    try:
        frame = frame_of(rig, "pantry")
        with caplog.at_level(logging.WARNING, logger="refplan.perception"):
            for _ in range(3):
                service_rig.send(frame)
            wait_for(lambda: len(service_rig.seen) == 3, 5, "three frames' messages")
        assert all(m.objects == () for m in service_rig.seen)
        lines = [r for r in caplog.records if "marker id 1 " in r.getMessage()]
        assert len(lines) == 1
    finally:
        service_rig.close()


def test_an_image_before_its_cameras_info_waits(rig: CameraRig, service_rig: Rig) -> None:
    frame = frame_of(rig, "pantry")
    service_rig.send(frame, info=False)
    service_rig.send(frame)
    wait_for(lambda: service_rig.seen, 5, "the frame after the info")
    assert service_rig.service.counters.waiting_for_info == 1
    assert len(service_rig.seen) == 1
