"""`python -m services.sim`: the SAPIEN simulation behind the skill interface."""

from __future__ import annotations

import argparse
import logging
import math
import sys
import time
from pathlib import Path

from services.runtime.config import ConfigError
from services.runtime.lifecycle import ServiceContext, run_service
from services.world.disturbance_script import load_script
from services.world.robot import SkillRefused
from services.world.robot_journal import RobotJournal
from services.world.robot_server import add_robot_arguments, run_clock
from services.world.scene import load_scene

log = logging.getLogger("refplan.sim")

CATCH_UP_S = 1.0  # at a finite rate, lag behind wall time (camera frames) made up to this


def _rate(text: str) -> float:
    """A real-time factor: a positive number, or `max` (as fast as the machine allows)."""
    if text == "max":
        return math.inf
    try:
        rate = float(text)
    except ValueError:
        rate = 0.0
    if not rate > 0 or math.isinf(rate):
        raise argparse.ArgumentTypeError(f"expected a positive number or 'max', got {text!r}")
    return rate


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.sim",
        description="The SAPIEN simulation of a scene: the Fetch robot runs the skills "
        "(approach, move, grasp, drop) physically, stationary cameras render, disturbances "
        "move objects. Owns the clock; serves sim/skill, sim/skill/cancel, sim/disturb.",
    )
    parser.add_argument("--scene", type=Path, required=True, help="the scene file (TOML)")
    parser.add_argument(
        "--rate",
        type=_rate,
        default=1.0,
        help="real-time factor: 1.0 for watching, max for tests and benchmarks "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--cameras",
        default="all",
        help="cameras that render, comma-separated, 'all' or 'none'; ground truth goes "
        "out at the scene cameras' frame steps either way (default: %(default)s)",
    )
    parser.add_argument(
        "--disturbances-seen-by",
        choices=("camera", "report"),
        default="report",
        help="who tells the kb what a disturbance (a person moving things) did: 'camera' "
        "leaves it to perception (the stack runs it and a kb with --scene), 'report' "
        "sends the new placement to the kb at once, for stacks without a camera "
        "(default: %(default)s)",
    )
    add_robot_arguments(
        parser,
        "the simulation journals its clock, inputs and consumed disturbances in <run-dir>/sim and re-simulates them after a restart",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        scene = load_scene(args.scene)
        script = load_script(args.disturbances) if args.disturbances else ()
    except ConfigError as error:
        print(f"sim: error: {error}", file=sys.stderr)
        return 2
    names = {c.name for c in scene.spec.cameras}
    cameras = (
        sorted(names)
        if args.cameras == "all"
        else []
        if args.cameras == "none"
        else [c for c in args.cameras.split(",") if c]
    )
    if unknown := sorted(set(cameras) - names):
        print(
            f"sim: error: --cameras: {args.scene} has no camera {', '.join(unknown)} "
            f"(it has {', '.join(sorted(names)) or 'none'})",
            file=sys.stderr,
        )
        return 2
    # SAPIEN and the world are built before the bus opens (no threads of Zenoh's yet).
    from services.sim.camera import CameraRig
    from services.sim.engine import Simulation
    from services.sim.robot import SimRobot
    from services.sim.service import SimService
    from services.sim.world import build_world

    started = time.monotonic()
    robot = SimRobot(Simulation(build_world(scene)), seen_by=args.disturbances_seen_by)
    journal = RobotJournal(args.run_dir / "sim") if args.run_dir else None
    memory = journal.load() if journal is not None else None
    if memory is not None and memory.inputs:
        robot.resume(memory)  # the script was armed then: it is among the inputs
    else:
        try:
            for disturbance in script:
                robot.disturb(disturbance)
        except SkillRefused as error:
            print(f"sim: error: {args.disturbances}: {error.detail}", file=sys.stderr)
            return 2
    rig = CameraRig(robot.sim.world, cameras) if cameras else None
    if rig is not None:
        rig.render_now()  # lavapipe compiles its shaders on the first frame (seconds)
    log.info("world ready at step %d after %.1f s", robot.step, time.monotonic() - started)

    def serve(ctx: ServiceContext) -> None:
        if journal is not None:
            ctx.at_close(journal.close)
        service = SimService(
            ctx.bus, robot, rig=rig, journal=journal, effects_patience_s=args.effects_patience_s
        )
        service.start()
        ctx.ready()
        period_s = 0.0 if math.isinf(args.rate) else scene.spec.physics.dt_s / args.rate
        run_clock(service, ctx.stop, period_s, catch_up_s=CATCH_UP_S)

    return run_service("sim", serve)


if __name__ == "__main__":
    sys.exit(main())
