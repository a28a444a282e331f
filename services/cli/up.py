"""`refplan up`: start a stack of services under the supervisor."""

from __future__ import annotations

import argparse
from pathlib import Path

from services.runtime.config import DEFAULT_PORT, ConfigError
from services.supervisor.launch import REPO_ROOT, run_up

NAME = "up"
HELP = "host the Zenoh router and run a stack of services until Ctrl-C (recorded to MCAP)"
DEFAULT_STACK = REPO_ROOT / "deploy" / "stacks" / "closed-loop.toml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--stack",
        type=Path,
        default=DEFAULT_STACK,
        help="stack file under deploy/stacks (default: %(default)s)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=DEFAULT_PORT,
        help="router port on 127.0.0.1 (default: %(default)s)",
    )
    parser.add_argument(
        "--namespace",
        default="default",
        help="key prefix refplan/<namespace>/ (default: %(default)s)",
    )
    parser.add_argument(
        "--recordings",
        type=Path,
        default=REPO_ROOT / "recordings",
        help="folder for the run's MCAP file (default: %(default)s)",
    )


def run(args: argparse.Namespace) -> int:
    try:
        return run_up(
            args.stack, port=args.port, namespace=args.namespace, recordings=args.recordings
        )
    except ConfigError as error:
        print(f"refplan up: error: {error}")
        return 2
