"""Marker outlines on real frames: the fetch-cup scene rendered by SAPIEN, the cup's pose
from perception's own estimator, and the outline the web page draws for it, checked
against the pixels where the marker detector found the tag's corners (no test double:
every input is what the running system would publish)."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.perception import ObjectObservations
from services.perception.catalogue import Catalogue
from services.perception.estimator import Estimator
from services.perception.markers import MarkerDetector, decode_grey
from services.sim.camera import CameraRig
from services.sim.world import build_world
from services.ui.camera_view import outlines
from services.world.scene import load_scene
from tests.perception.test_perception import PLACES, put_cup
from tests.sim.support import FETCH_CUP

pytestmark = pytest.mark.integration

# The cup on each furniture at the poses perception is tested at (its tag turned from
# facing the camera to well across its line of sight: the tag is on one side of the cup,
# and the outline, centred on the cup, must frame it wherever it faces).
SLACK = 2.5  # the outline may be this much wider than the tag's own extent, no more


@pytest.fixture(scope="module")
def rig() -> CameraRig:
    rig = CameraRig(build_world(load_scene(FETCH_CUP)))
    rig.render_now()  # the renderer's warm-up
    return rig


@pytest.mark.parametrize(("base", "camera", "x", "y", "yaw"), PLACES)
def test_the_outline_frames_the_detected_tag_in_the_rendered_image(
    rig: CameraRig, base: str, camera: str, x: float, y: float, yaw: float
) -> None:
    put_cup(rig.world, base, x, y, yaw)
    frame = next(f for f in rig.render_now() if f.camera == camera)
    grey = decode_grey(frame.jpeg)
    assert grey is not None
    estimate = Estimator(Catalogue.of(rig.world.scene)).frame(camera, grey, frame.info)
    seen = ObjectObservations(camera=camera, step=0, objects=estimate.objects)
    (box,) = outlines(frame.info, seen)
    assert (box["object"], box["marker_id"]) == ("cup1", 1)

    (tag,) = MarkerDetector().detect(grey)  # where the tag's pixels are, found in the image
    corners = tag.corners
    u, v, half = box["u"], box["v"], box["half"]
    inside = (np.abs(corners[:, 0] - u) <= half) & (np.abs(corners[:, 1] - v) <= half)
    assert inside.all(), (box, corners.round(1).tolist())
    extent = float(np.abs(corners - corners.mean(axis=0)).max())
    assert half <= SLACK * extent, (box, corners.round(1).tolist())
