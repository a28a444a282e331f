"""`python -m services.kb`: the knowledge base service."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from services.kb.journal import Journal
from services.kb.knowledge import KnowledgeBase
from services.kb.regions import load_region_map
from services.kb.service import DEFAULT_UNSEEN_AFTER_S, UNKNOWN_BASE, KbService, resume_run
from services.kb.simtime import DEFAULT_MAX_LEAD_NS, NS_PER_S
from services.pddl import PddlError, load_domain, load_problem
from services.runtime.config import ConfigError
from services.runtime.lifecycle import ServiceContext, run_service
from services.world.scene import load_scene, region_map_of


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.kb",
        description="The knowledge base: world state from a PDDL problem, revisions, typed "
        "deltas, validated updates, placements from perception.",
    )
    parser.add_argument("--domain", type=Path, required=True, help="domain.pddl")
    parser.add_argument("--problem", type=Path, required=True, help="the initial problem")
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--regions",
        type=Path,
        help="region map (TOML) turning observed "
        "poses into placement facts; without it (or --scene), observations are ignored",
    )
    where.add_argument(
        "--scene",
        type=Path,
        help="the scene file (TOML): the region map is generated from its furniture "
        "regions (the simulation builds the same regions from it)",
    )
    parser.add_argument(
        "--unseen-after-s",
        type=_non_negative_float,
        default=DEFAULT_UNSEEN_AFTER_S,
        metavar="S",
        help="an object a camera should see where the kb places it, but that no frame "
        f"has shown for S seconds of sim time, is moved to {UNKNOWN_BASE!r} "
        "(default: %(default)g)",
    )
    parser.add_argument(
        "--run-dir",
        type=Path,
        help="the run's folder: the kb keeps its "
        "journal and snapshots in <run-dir>/kb and resumes from them",
    )
    parser.add_argument(
        "--snapshot-every",
        type=int,
        default=50,
        metavar="N",
        help="write a snapshot every N revisions (default: %(default)s)",
    )
    parser.add_argument(
        "--max-stamp-lead-s",
        type=_non_negative_float,
        default=DEFAULT_MAX_LEAD_NS / NS_PER_S,
        metavar="S",
        help="refuse an update stamped more than S seconds of sim time ahead of the time "
        "the kb knows from the robot's clock and skill events (default: %(default)g)",
    )
    parser.add_argument("--name", default="kb", help="service name (default: %(default)s)")
    return parser.parse_args(argv)


def _non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 <= value < 1e9:  # also refuses nan and inf
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1e9), got {text}")
    return value


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        domain = load_domain(args.domain)
        problem = load_problem(args.problem, domain)
        region_map = (
            load_region_map(args.regions)
            if args.regions
            else region_map_of(load_scene(args.scene))
            if args.scene
            else None
        )
    except (PddlError, ConfigError) as error:
        print(f"kb: error: {error}", file=sys.stderr)
        return 2

    def serve(ctx: ServiceContext) -> None:
        kb = KnowledgeBase(domain, problem)
        stamp_ns = 0
        journal = Journal(args.run_dir / "kb", args.snapshot_every) if args.run_dir else None
        if journal is not None:
            ctx.at_close(journal.close)
            resumed = resume_run(kb, journal)
            kb, stamp_ns = resumed.kb, resumed.stamp_ns
        service = KbService(
            ctx.bus,
            kb,
            journal=journal,
            region_map=region_map,
            run_id=os.environ.get("REFPLAN_RUN_ID", ""),
            stamp_ns=stamp_ns,
            max_lead_ns=round(args.max_stamp_lead_s * NS_PER_S),
            unseen_after_ns=round(args.unseen_after_s * NS_PER_S),
        )
        service.start()
        ctx.ready()
        ctx.stop.wait()

    return run_service(args.name, serve)


if __name__ == "__main__":
    sys.exit(main())
