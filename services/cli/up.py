"""`refplan up`: start a stack of services under the supervisor."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from services.runtime.config import DEFAULT_PORT, ConfigError, check_namespace, check_port
from services.supervisor.console import Console
from services.supervisor.launch import REPO_ROOT, StackRefused, run_up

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
        default=None,
        help=f"router port on 127.0.0.1 (default: {DEFAULT_PORT}, or a free port if another "
        "stack holds it)",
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
        help="folder for the run's MCAP file, its run folder and the run-info file "
        "`.stack.json` the CLI reads (default: %(default)s)",
    )


def run(args: argparse.Namespace) -> int:
    """0 after a clean stop; 1 if the stack could not start or was refused (port or
    checkout taken); 2 for bad arguments or a bad stack file."""
    console = Console(sys.stderr)
    try:
        if args.port is not None:
            check_port(args.port)
        check_namespace(args.namespace)
        return run_up(
            args.stack,
            port=args.port,
            namespace=args.namespace,
            recordings=args.recordings,
            console=console,
        )
    except ConfigError as error:
        console.say(f"error: {error}")
        return 2
    except StackRefused as error:
        console.say(f"refused: {error}")
        return 1
