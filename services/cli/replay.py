"""`refplan replay`: re-run a recording's decisions in-process and compare them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from services.pddl import PddlError, load_domain, load_problem
from services.recorder.errors import RecorderError
from services.replay.decisions import Plan, describe, replay_decisions

NAME = "replay"
HELP = "feed a recording's inputs to fresh kb, planner and executor; compare their plans"
REPO = Path(__file__).resolve().parents[2]
HOUSEHOLD = REPO / "domains" / "household"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path, help="an MCAP file written by `refplan up`")
    parser.add_argument(
        "--domain",
        type=Path,
        default=HOUSEHOLD / "domain.pddl",
        help="the run's domain (default: %(default)s)",
    )
    parser.add_argument(
        "--problem",
        type=Path,
        default=HOUSEHOLD / "problems" / "fetch-cup.pddl",
        help="the run's initial problem (default: %(default)s)",
    )
    parser.add_argument("--json", action="store_true", help="print the plans as JSON")


def run(args: argparse.Namespace) -> int:
    try:
        problem = load_problem(args.problem, load_domain(args.domain))
        result = replay_decisions(args.recording, problem)
    except (PddlError, RecorderError, OSError) as error:
        print(f"refplan replay: {error}")
        return 2
    if args.json:

        def plans(items: tuple[Plan, ...]) -> list[dict[str, object]]:
            return [
                {
                    "goal_id": p.goal_id,
                    "revision": p.revision,
                    "steps": [[a, *args] for a, args in p.steps],
                }
                for p in items
            ]

        print(
            json.dumps(
                {
                    "same": result.same,
                    "inputs": result.inputs,
                    "recorded": plans(result.recorded),
                    "replayed": plans(result.replayed),
                }
            )
        )
    else:
        print("\n".join(describe(result)))
    return 0 if result.same else 1
