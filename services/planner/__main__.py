"""`python -m services.planner`: plans goals with Fast Downward against kb states."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from services.pddl import PddlError, load_domain, load_problem
from services.pddl.fast_downward import DEFAULT_MEMORY_LIMIT_MB, DEFAULT_SEARCH
from services.planner.planning import (
    DEFAULT_MAX_TIME_LIMIT_S,
    DEFAULT_TIME_LIMIT_S,
    Planner,
    PlannerConfig,
)
from services.planner.service import PlannerService
from services.runtime.lifecycle import ServiceContext, run_service


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.planner",
        description="Plan requests (goal + kb revision) with Fast Downward; typed outcomes.",
    )
    parser.add_argument("--domain", type=Path, required=True, help="domain.pddl")
    parser.add_argument(
        "--problem",
        type=Path,
        required=True,
        help="a problem of the scenario (its objects; states come from the kb)",
    )
    parser.add_argument(
        "--search",
        default=shlex.join(DEFAULT_SEARCH),
        help="Fast Downward search options (default: %(default)r)",
    )
    parser.add_argument(
        "--time-limit-s",
        type=float,
        default=DEFAULT_TIME_LIMIT_S,
        help="CPU seconds per plan when a request asks for none (default: %(default)s)",
    )
    parser.add_argument(
        "--max-time-limit-s",
        type=float,
        default=DEFAULT_MAX_TIME_LIMIT_S,
        help="the most CPU seconds a request may ask for (default: %(default)s)",
    )
    parser.add_argument(
        "--memory-limit-mb",
        type=int,
        default=DEFAULT_MEMORY_LIMIT_MB,
        help="address space of each Fast Downward process, MiB (default: %(default)s)",
    )
    parser.add_argument(
        "--cache-size",
        type=int,
        default=128,
        help="identical requests answered from this many (default: %(default)s)",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        problem = load_problem(args.problem, load_domain(args.domain))
    except PddlError as error:
        print(f"planner: error: {error}", file=sys.stderr)
        return 2
    try:
        config = PlannerConfig(
            search=tuple(shlex.split(args.search)),
            time_limit_s=args.time_limit_s,
            max_time_limit_s=args.max_time_limit_s,
            memory_limit_mb=args.memory_limit_mb,
            cache_size=args.cache_size,
        )
    except (PddlError, ValueError) as error:
        print(f"planner: error: {error}", file=sys.stderr)
        return 2
    planner = Planner(problem, config)

    def serve(ctx: ServiceContext) -> None:
        PlannerService(ctx.bus, planner).start()
        ctx.ready()
        ctx.stop.wait()
        planner.stop()  # the running search, before the bus waits for its handler

    return run_service("planner", serve)


if __name__ == "__main__":
    sys.exit(main())
