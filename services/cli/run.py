"""`refplan run`: one run of an experiment scenario, headless, start to end.

    refplan run domains/household/experiments/fetch-cup.toml
    refplan run domains/household/experiments/fetch-cup.toml --rate max --json

Starts the scenario's stack under the supervisor (as `refplan up`, with the scenario's
scene, problem and disturbances put in), submits its goal, lets the disturbances
happen, waits for the goal to end and stops the stack. Then it prints how the run went,
read from the run's recording: the outcome, the actions scheduled and succeeded, the
replans, the goal's sim and wall seconds, each disturbance's replan latency and the
recording's path. Progress goes to stderr. The scenario format: docs/experiments.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from services.bench.errors import BenchError
from services.bench.experiment import outcome_fields, run_experiment, stack_files
from services.cli.exits import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from services.runtime.config import ConfigError
from services.scenarios.experiment import load_scenario
from services.supervisor.launch import REPO_ROOT

NAME = "run"
HELP = "run an experiment scenario headless: start its stack, run its goal, print the outcome"

EPILOG = """\
exit status: 0 the goal was reached, 1 it failed, was cancelled at the scenario's
sim-time limit or the stack did not start, 2 a bad scenario (or a file it names)

example:
  refplan run domains/household/experiments/fetch-cup.toml --rate max
"""


def rate(text: str) -> str:
    """A real-time factor for the simulation: a positive number or `max`."""
    if text == "max":
        return text
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number or 'max', got {text!r}")
    return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EPILOG
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="the scenario file (TOML)")
    parser.add_argument(
        "--rate",
        type=rate,
        default=None,
        help="the simulation's real-time factor: 1.0 to watch, max for tests and benchmarks "
        "(default: the stack's)",
    )
    parser.add_argument(
        "--recordings",
        type=Path,
        default=REPO_ROOT / "recordings",
        help="folder for the run's recording and run folder (default: %(default)s)",
    )
    parser.add_argument("--json", action="store_true", help="print the outcome as JSON")


def run(args: argparse.Namespace) -> int:
    try:
        scenario = load_scenario(args.scenario)
        files = stack_files(scenario, rate=args.rate)
    except ConfigError as error:
        print(f"refplan {NAME}: {error}", file=sys.stderr)
        return EXIT_USAGE
    try:
        result = run_experiment(scenario, args.recordings, files=files, progress=_progress)
    except ConfigError as error:
        print(f"refplan {NAME}: {error}", file=sys.stderr)
        return EXIT_USAGE
    except BenchError as error:
        print(f"refplan {NAME}: {error}", file=sys.stderr)
        return EXIT_FAILED
    fields = outcome_fields(result)
    if args.json:
        print(json.dumps(fields, indent=2))
    else:
        print(_text(fields))
    return EXIT_OK if fields["outcome"] == "reached" else EXIT_FAILED


def _text(fields: dict[str, Any]) -> str:
    def seconds(value: float | None) -> str:
        return "-" if value is None else f"{value:.2f} s"

    lines = [
        f"{fields['scenario']}: {fields['outcome']}"
        + (f" ({fields['reason']})" if fields["reason"] else ""),
        f"actions: {fields['actions_scheduled']} scheduled, "
        f"{fields['actions_succeeded']} succeeded; replans: {fields['replans']}",
        f"goal: {seconds(fields['sim_s'])} of sim time, {seconds(fields['wall_s'])} wall "
        f"(the whole run {seconds(fields['run_wall_s'])} wall, start-up included)",
    ]
    for d in fields["disturbances"]:
        lines.append(
            f"disturbance {d['disturbance_id']} at {d['applied_sim_s']:.2f} s: new plan "
            f"dispatched after {seconds(d['replan_latency_sim_s'])} of sim time, "
            f"{seconds(d['decision_latency_wall_s'])} wall from the camera frame"
        )
    lines.append(
        f"perception: {fields['perception_detections']} detections, p95 error "
        f"{'-' if fields['perception_error_p95_mm'] is None else fields['perception_error_p95_mm']} mm"
    )
    lines.append(f"recording: {fields['recording']}")
    return "\n".join(lines)


def _progress(line: str) -> None:
    print(f"run: {line}", file=sys.stderr, flush=True)
