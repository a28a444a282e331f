"""`python -m services.perception`: AprilTag markers in the camera frames to object poses."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from services.perception.catalogue import Catalogue
from services.perception.estimator import Estimator
from services.perception.markers import (
    DEFAULT_REFINEMENT,
    DEFAULT_UPSCALE,
    REFINEMENTS,
    MarkerDetector,
)
from services.perception.service import PerceptionService
from services.runtime.config import ConfigError
from services.runtime.lifecycle import ServiceContext, run_service
from services.world.scene import load_scene


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.perception",
        description="Camera perception: detects the scene's AprilTag 36h11 markers in "
        "sim/camera/<name>/image (with /info), estimates each object's world pose and its "
        "uncertainty, publishes perception/objects per frame.",
    )
    parser.add_argument(
        "--scene",
        type=Path,
        required=True,
        help="the scene file (TOML): marker ids, edges and mounts, and the surfaces",
    )
    parser.add_argument(
        "--refinement",
        choices=sorted(REFINEMENTS),
        default=DEFAULT_REFINEMENT,
        help="OpenCV's corner refinement (default: %(default)s)",
    )
    parser.add_argument(
        "--upscale",
        type=int,
        choices=(1, 2, 3, 4),
        default=DEFAULT_UPSCALE,
        help="detect on the image upscaled this many times (default: %(default)s)",
    )
    parser.add_argument("--name", default="perception", help="service name (default: %(default)s)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        scene = load_scene(args.scene)
    except ConfigError as error:
        print(f"perception: error: {error}", file=sys.stderr)
        return 2
    estimator = Estimator(Catalogue.of(scene), MarkerDetector(args.refinement, args.upscale))

    def serve(ctx: ServiceContext) -> None:
        PerceptionService(ctx.bus, estimator).start()
        ctx.ready()
        ctx.stop.wait()

    return run_service(args.name, serve)


if __name__ == "__main__":
    sys.exit(main())
