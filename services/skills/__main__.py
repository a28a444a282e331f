"""`python -m services.skills`: the symbolic skill server (the robot without simulation)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from services.pddl import PddlError, load_domain, load_problem
from services.runtime.config import ConfigError
from services.runtime.lifecycle import ServiceContext, run_service
from services.skills.symbolic import SymbolicRobot
from services.world.disturbance_script import load_script
from services.world.robot import SkillRefused
from services.world.robot_journal import RobotJournal
from services.world.robot_server import RobotServer, add_robot_arguments, run_clock


def _duration(text: str) -> tuple[str, int]:
    action, sep, steps = text.partition("=")
    if not sep or not steps.isdigit():
        raise argparse.ArgumentTypeError(f"expected ACTION=STEPS (or *=STEPS), got {text!r}")
    return action, int(steps)


def _failure(text: str) -> tuple[str, int]:
    action, sep, number = text.partition(":")
    if not sep or not number.isdigit() or int(number) < 1:
        raise argparse.ArgumentTypeError(f"expected ACTION:N (the N-th call fails), got {text!r}")
    return action, int(number)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.skills",
        description="A symbolic robot behind the skill interface: each skill takes a number "
        "of steps, checks its precondition again at the end, and sends its "
        "effects to the kb. Owns the clock. Failures and disturbances can be "
        "injected.",
    )
    parser.add_argument("--domain", type=Path, required=True)
    parser.add_argument("--problem", type=Path, required=True)
    parser.add_argument(
        "--dt-s", type=float, default=0.05, help="sim time per step (default: %(default)s)"
    )
    parser.add_argument(
        "--step-period-s",
        type=float,
        default=None,
        help="wall time per step (default: dt, i.e. real time)",
    )
    parser.add_argument(
        "--duration",
        type=_duration,
        action="append",
        default=[],
        metavar="ACTION=STEPS",
        help="steps a skill takes (default: *=20)",
    )
    parser.add_argument(
        "--fail",
        type=_failure,
        action="append",
        default=[],
        metavar="ACTION:N",
        help="make the N-th call of ACTION fail (repeatable)",
    )
    add_robot_arguments(
        parser,
        "the robot journals its clock, consumed disturbances and calls in <run-dir>/skills and resumes from them after a restart",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        problem = load_problem(args.problem, load_domain(args.domain))
        script = load_script(args.disturbances) if args.disturbances else ()
    except (PddlError, ConfigError) as error:
        print(f"skills: error: {error}", file=sys.stderr)
        return 2
    failures: dict[str, set[int]] = {}
    for action, number in args.fail:
        failures.setdefault(action, set()).add(number)
    robot = SymbolicRobot(problem, dict([("*", 20), *args.duration]), failures)
    try:
        for disturbance in script:
            robot.disturb(disturbance)
    except SkillRefused as error:
        print(f"skills: error: {args.disturbances}: {error.detail}", file=sys.stderr)
        return 2

    def serve(ctx: ServiceContext) -> None:
        journal = RobotJournal(args.run_dir / "skills") if args.run_dir else None
        if journal is not None:
            ctx.at_close(journal.close)
            robot.resume(journal.load())
        server = RobotServer(
            ctx.bus,
            robot,
            dt_ns=round(args.dt_s * 1e9),
            journal=journal,
            effects_patience_s=args.effects_patience_s,
        )
        server.start()
        if server.world.fetch():
            robot.world_changed(server.world.state)
        ctx.ready()
        run_clock(server, ctx.stop, args.step_period_s or args.dt_s)

    return run_service("skills", serve)


if __name__ == "__main__":
    sys.exit(main())
