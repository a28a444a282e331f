"""The perception service: the bus adapter of `Estimator` (camera infos and images in,
`perception/objects` out, one message per frame that decodes, also when it shows nothing).

Rules:
- A camera's latest `CameraInfo` is used for its images; an image before any info of
  its camera is skipped (counted as `waiting_for_info`).
- A frame that fails to decode, or whose info does not fit it, is logged, counted
  (`failed_frames`) and skipped; the service goes on with the next.
- An unknown marker id is ignored, with one log line per id over the service's life.
- The observations carry the image's stamp and step (sim time), never the wall clock.
- Each frame's detections also go out as boxes for Foxglove's 3D panel
  (`perception/scene`, services/perception/scene3d.py).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CameraInfo, CompressedImage
from schemas.perception import PERCEPTION_OBJECTS, PERCEPTION_SCENE, ObjectObservations
from services.perception.estimator import BadFrame, Estimator
from services.perception.markers import decode_grey
from services.perception.scene3d import DetectionScene
from services.runtime.bus import Bus

log = logging.getLogger("refplan.perception")


@dataclass
class Counters:
    frames: int = 0  # frames estimated and published
    detections: int = 0  # objects published, over all frames
    failed_frames: int = 0
    waiting_for_info: int = 0
    detection_s: list[float] = field(default_factory=list)  # per frame, for benchmarks only


def camera_of(key: str) -> str:
    """The camera name in `.../sim/camera/<name>/image|info`."""
    chunks = key.split("/")
    return chunks[-2] if len(chunks) >= 2 else key


class PerceptionService:
    def __init__(self, bus: Bus, estimator: Estimator) -> None:
        self.bus = bus
        self.estimator = estimator
        self.infos: dict[str, CameraInfo] = {}
        self.unknown_reported: set[int] = set()
        self.counters = Counters()
        self.scene = DetectionScene()

    def start(self) -> None:
        self.bus.subscribe(CAMERA_INFO, self.on_info)
        self.bus.subscribe(CAMERA_IMAGE, self.on_image)

    def on_info(self, info: CameraInfo, key: str) -> None:
        self.infos[camera_of(key)] = info

    def on_image(self, image: CompressedImage, key: str) -> None:
        camera = camera_of(key)
        info = self.infos.get(camera)
        if info is None:
            self.counters.waiting_for_info += 1
            return
        started = time.perf_counter()  # measured for the benchmark, never decided on
        grey = decode_grey(image.data)
        if grey is None:
            self._failed(
                f"camera {camera!r}: frame at step {image.step} "
                f"({len(image.data)} bytes, format {image.format!r}) does not decode"
            )
            return
        try:
            estimate = self.estimator.frame(camera, grey, info)
        except BadFrame as error:
            self._failed(f"frame at step {image.step}: {error}")
            return
        self.counters.detection_s.append(time.perf_counter() - started)
        for marker_id in estimate.unknown_ids:
            if marker_id not in self.unknown_reported:
                self.unknown_reported.add(marker_id)
                log.warning(
                    "camera %r: marker id %d is no object of the scene: ignored (said once per id)",
                    camera,
                    marker_id,
                )
        self.counters.frames += 1
        self.counters.detections += len(estimate.objects)
        observations = ObjectObservations(
            stamp_ns=image.stamp_ns,
            camera=camera,
            step=image.step,
            objects=estimate.objects,
            in_view=estimate.in_view,
        )
        self.bus.publish(PERCEPTION_OBJECTS, observations)
        self.bus.publish(PERCEPTION_SCENE, self.scene.update(observations))

    def _failed(self, what: str) -> None:
        self.counters.failed_frames += 1
        log.warning("%s: skipped (%d failed frames so far)", what, self.counters.failed_frames)
