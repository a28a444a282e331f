"""`refplan replay`: re-decide a recorded run in-process and compare the plans.

Everything the replay needs comes from the recording: the run's domain and problem from its
metadata, the inputs from its messages (every part of a run whose recorder restarted).
`--domain` / `--problem` replace the recorded files, to see what the same inputs would have
decided in another world (or to replay a recording made before recordings carried them).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from services.cli.exits import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from services.pddl import PddlError
from services.recorder.errors import RecorderError
from services.replay.decisions import Plan, ReplayResult, describe, replay_decisions
from services.replay.errors import ReplayError
from services.runtime.config import ConfigError

NAME = "replay"
HELP = (
    "re-decide a recorded run: feed its inputs to fresh kb, planner and executor built from "
    "what the recording says the run used; compare their plans"
)
EXIT_SAME, EXIT_DIFFERENT, EXIT_BAD_INPUT = EXIT_OK, EXIT_FAILED, EXIT_USAGE


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = (
        "exit status: 0 same plans, 1 different, 2 the recording (or a file) cannot be "
        "replayed.\nexample: refplan replay recordings/fixtures/fetch-cup-disturbed.mcap"
    )
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument(
        "recording",
        type=Path,
        metavar="FILE",
        help="an MCAP file written by `refplan up` (any part of the run; all parts are read)",
    )
    parser.add_argument(
        "--domain", type=Path, metavar="FILE", help="replay with this domain instead of the run's"
    )
    parser.add_argument(
        "--problem",
        type=Path,
        metavar="FILE",
        help="replay from this initial problem instead of the run's",
    )
    parser.add_argument(
        "--resim",
        action="store_true",
        help="re-simulate a SAPIEN run instead: rebuild its scene from the recording, "
        "re-apply its inputs (sim/input) at their steps and compare every recorded pose "
        "(sim/truth) bit for bit, reporting the first difference",
    )
    parser.add_argument(
        "--scene",
        type=Path,
        metavar="FILE",
        help="re-simulate with this scene instead of the run's",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    if args.resim or args.scene:
        return _resim(args)
    try:
        files = _overrides(args)
        names = {name: str(getattr(args, name)) for name in files}
        result = replay_decisions(args.recording, files=files, file_names=names)
    except (ReplayError, PddlError, RecorderError, ConfigError) as error:
        print(f"refplan replay: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(json.dumps(_as_json(result)) if args.json else "\n".join(describe(result)))
    return EXIT_SAME if result.same else EXIT_DIFFERENT


def _resim(args: argparse.Namespace) -> int:
    from services.replay.resim import resim_recording

    try:
        result = resim_recording(args.recording, _overrides(args, ("domain", "problem", "scene")))
    except ReplayError as error:
        print(f"refplan replay: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    difference = result.difference
    if args.json:
        found = (
            None
            if difference is None
            else {
                "step": difference.step,
                "what": difference.what,
                "recorded": difference.recorded,
                "resimulated": difference.resimulated,
            }
        )
        print(
            json.dumps(
                {
                    "same": result.same,
                    "inputs": result.inputs,
                    "frames": result.frames,
                    "steps": result.steps,
                    "difference": found,
                }
            )
        )
    else:
        print(
            f"re-simulated {result.steps} steps, {result.inputs} inputs re-applied, "
            f"{result.frames} recorded truth frames bit-exact"
        )
        print("same" if difference is None else f"DIFFERENT: first difference at {difference}")
    return EXIT_SAME if result.same else EXIT_DIFFERENT


def _overrides(
    args: argparse.Namespace, names: tuple[str, ...] = ("domain", "problem")
) -> dict[str, str]:
    """The text of the files given on the command line."""
    files: dict[str, str] = {}
    for name in names:
        path: Path | None = getattr(args, name)
        if path is not None:
            try:
                files[name] = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as error:
                reason = getattr(error, "strerror", None) or str(error)
                raise ReplayError(f"--{name} {str(path)!r}: cannot read: {reason}") from None
    return files


def _plans(items: tuple[Plan, ...]) -> list[dict[str, object]]:
    return [
        {"goal_id": p.goal_id, "revision": p.revision, "steps": [[a, *x] for a, x in p.steps]}
        for p in items
    ]


def _as_json(result: ReplayResult) -> dict[str, object]:
    return {
        "same": result.same,
        "inputs": result.inputs,
        "fed": dict(result.fed),
        "services": list(result.services),
        "recorded": _plans(result.recorded),
        "replayed": _plans(result.replayed),
        "replies_differ": list(result.replies_differ),
        "diverged": list(result.diverged),
        "unread": dict(result.unread),
    }
