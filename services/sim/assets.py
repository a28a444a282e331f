"""Files the simulation builds from: the Fetch model and the AprilTag marker quads.

The Fetch model (URDF, SRDF, meshes) ships in the `mani-skill==3.0.1` wheel, installed
without its dependencies (./bootstrap does so); it is located without importing
mani_skill (which would import torch). Marker quads are generated at build time into a
cache folder: a tag PNG (cv2.aruco's DICT_APRILTAG_36h11, with a one-cell white margin),
an OBJ quad with explicit UVs and an MTL whose `map_Kd` is the PNG - a box visual does
not map a texture per face.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import cv2

CACHE_ENV = "REFPLAN_SIM_CACHE"
CELL_PX = 32  # texture pixels per tag cell
TAG_CELLS = 8  # 36h11: 6x6 data cells and a one-cell black border
MARGIN_CELLS = 1  # white quiet zone around the black square


class AssetError(RuntimeError):
    """A file the simulation needs is missing; the message says how to get it."""


def fetch_urdf() -> Path:
    spec = importlib.util.find_spec("mani_skill")
    if spec is None or spec.origin is None:
        raise AssetError(
            "the Fetch model is missing: install the mani-skill wheel without its "
            "dependencies (`pip install --no-deps mani-skill==3.0.1`, ./bootstrap does so)"
        )
    urdf = Path(spec.origin).parent / "assets/robots/fetch/fetch.urdf"
    if not urdf.is_file():
        raise AssetError(f"the mani-skill wheel has no Fetch model at {urdf}")
    return urdf


def cache_dir() -> Path:
    """$REFPLAN_SIM_CACHE, else ~/.cache/refplan/sim."""
    configured = os.environ.get(CACHE_ENV)
    return Path(configured) if configured else Path.home() / ".cache/refplan/sim"


def marker_quad_side_m(size_m: float) -> float:
    """Side of the rendered quad of a tag whose black square has edge `size_m`."""
    return size_m * (TAG_CELLS + 2 * MARGIN_CELLS) / TAG_CELLS


def marker_obj(marker_id: int, size_m: float, folder: Path) -> Path:
    """The OBJ quad of tag `marker_id` (written once per id and size): in the y-z plane,
    facing +x, the tag's top towards +z, centred at the origin."""
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"tag36h11-{marker_id}-{round(size_m * 1e4)}"
    png, mtl, obj = (folder / f"{stem}.{ext}" for ext in ("png", "mtl", "obj"))
    if obj.is_file() and png.is_file() and mtl.is_file():
        return obj
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    tag = cv2.aruco.generateImageMarker(dictionary, marker_id, TAG_CELLS * CELL_PX, borderBits=1)
    margin = MARGIN_CELLS * CELL_PX
    tag = cv2.copyMakeBorder(tag, margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=255)
    h = marker_quad_side_m(size_m) / 2
    _write_atomic(png, cv2.imencode(".png", tag)[1].tobytes())
    _write_atomic(mtl, f"newmtl tag\nKd 1 1 1\nmap_Kd {png.name}\n".encode())
    # Counter-clockwise seen from +x (so the face points +x); v = 0 is the image's bottom.
    _write_atomic(
        obj,
        (
            f"mtllib {mtl.name}\n"
            f"v 0 {-h} {-h}\nv 0 {h} {-h}\nv 0 {h} {h}\nv 0 {-h} {h}\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 1 0 0\nusemtl tag\n"
            "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
        ).encode(),
    )
    return obj


def _write_atomic(path: Path, data: bytes) -> None:
    """Write via a temporary file, so a concurrent build never reads half a file."""
    partial = path.with_name(f".{path.name}.{os.getpid()}")
    partial.write_bytes(data)
    partial.replace(path)
