"""AprilTag 36h11 detection in a grey image, with OpenCV's aruco module.

Why `CORNER_REFINE_APRILTAG`, on the image upscaled twice: corner accuracy, and with it
range accuracy. The scene's tags are small in the image (a 6 cm tag at 1.8-2.4 m is
15-20 px wide), where a corner error of a fraction of a pixel is centimetres of range.
Measured on SAPIEN renders of the fetch-cup scene during development (a one-off script,
not a project command: 36 random placements of the cup on the two shelves and the table,
both cameras, ~30 views showing the tag; the error is of the object's position against
the ground truth, with the resting prior of services/perception/resting.py; the tests
in tests/perception keep the essentials: < 5 mm at six placements, and default corners
putting the marker's range > 3x further off than refined ones):
- no refinement (OpenCV's default): 28 found, p50 79 mm, p95 226 mm (its corners sit
  on the pixel grid of the thresholded contour: the range comes out ~15 cm long);
- `CORNER_REFINE_APRILTAG` on the native image: p50 0.7 mm, p95 1.1 mm, but only 12 of
  the tags found - the AprilTag quad detector OpenCV runs for this method misses quads
  under ~20 px;
- the same on the image upscaled 2x (bilinear): all 30 found (and 32 detections in a
  second draw of 36), p50 0.5 mm, p95 1.4 mm, ~17 ms per 640x480 frame (4.7 ms native); 3x costs
  34 ms and gains nothing.
So no other AprilTag library is needed: OpenCV's method is the AprilTag library's own
edge fit. Corners are mapped back to the native image's pixel coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

REFINEMENTS = {
    "none": cv2.aruco.CORNER_REFINE_NONE,
    "subpix": cv2.aruco.CORNER_REFINE_SUBPIX,
    "contour": cv2.aruco.CORNER_REFINE_CONTOUR,
    "apriltag": cv2.aruco.CORNER_REFINE_APRILTAG,
}
DEFAULT_REFINEMENT = "apriltag"
DEFAULT_UPSCALE = 2
# A tag 15 px wide has cells of 2 px: bits sampled at the refined corners come out wrong
# more often than OpenCV's default 0.6 of the family's correctable bits allows (the cup
# facing the pantry camera was not decoded at all). 36h11 keeps a Hamming distance of 11
# between codes: a tag is read as another id only with 6 or more of its 36 bits wrong.
ERROR_CORRECTION_RATE = 1.0


@dataclass(frozen=True)
class Detection:
    """One tag: its id and its four corners in pixels, in OpenCV's order (the tag's
    top-left, top-right, bottom-right, bottom-left as the tag image shows them)."""

    marker_id: int
    corners: npt.NDArray[np.float64]  # shape (4, 2)
    refined: bool = True  # False: the fallback's contour corners (see MarkerDetector)


class MarkerDetector:
    """Detects with the chosen refinement on the upscaled image; a tag that this misses
    but OpenCV's default (contour corners, native image) finds is returned from the
    latter, marked unrefined (a tag facing a camera squarely at ~2 m was seen to need
    it). Its corners are worth ~1 px, not ~0.2 px (services/perception/uncertainty.py)."""

    def __init__(
        self, refinement: str = DEFAULT_REFINEMENT, upscale: int = DEFAULT_UPSCALE
    ) -> None:
        if refinement not in REFINEMENTS:
            raise ValueError(
                f"unknown corner refinement {refinement!r} (known: {', '.join(REFINEMENTS)})"
            )
        parameters = cv2.aruco.DetectorParameters()
        parameters.cornerRefinementMethod = REFINEMENTS[refinement]
        parameters.errorCorrectionRate = ERROR_CORRECTION_RATE
        dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
        if not 1 <= upscale <= 4:
            raise ValueError(f"upscale must be 1..4, got {upscale}")
        self.refinement, self.upscale = refinement, upscale
        self._detector = cv2.aruco.ArucoDetector(dictionary, parameters)
        fallback = cv2.aruco.DetectorParameters()
        fallback.errorCorrectionRate = ERROR_CORRECTION_RATE
        self._fallback = (
            cv2.aruco.ArucoDetector(dictionary, fallback) if refinement != "none" else None
        )

    def detect(self, grey: npt.NDArray[np.uint8]) -> list[Detection]:
        scale = self.upscale
        image = (
            grey
            if scale == 1
            else np.asarray(
                cv2.resize(grey, None, fx=scale, fy=scale, interpolation=cv2.INTER_LINEAR),
                dtype=np.uint8,
            )
        )
        found = _found(self._detector, image, scale, refined=self.refinement != "none")
        if self._fallback is not None:
            have = {d.marker_id for d in found}
            found += [
                d for d in _found(self._fallback, grey, 1, refined=False) if d.marker_id not in have
            ]
        return found


def _found(
    detector: cv2.aruco.ArucoDetector, image: npt.NDArray[np.uint8], scale: int, *, refined: bool
) -> list[Detection]:
    corners, ids, _ = detector.detectMarkers(image)
    if ids is None or len(ids) == 0:
        return []
    # Plain division maps them back: the detector's corners are in the convention of
    # pixel edges (x = 0 the left edge of the first pixel), as the renderer projects;
    # the pixel-centre mapping (c + 0.5) / scale - 0.5 measured 2.9 mm p95, not 1.4.
    return [
        Detection(
            marker_id=int(i),
            corners=np.asarray(c, dtype=np.float64).reshape(4, 2) / scale,
            refined=refined,
        )
        for c, i in zip(corners, np.asarray(ids).flatten(), strict=True)
    ]


def decode_grey(data: bytes) -> npt.NDArray[np.uint8] | None:
    """The grey image of JPEG or PNG bytes; None if they do not decode."""
    if not data:
        return None
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE)
    return None if image is None else np.asarray(image, dtype=np.uint8)
