"""`refplan tui`: the terminal UI on the running system (see services.ui.tui for the keys).

    refplan tui                  # the stack this checkout started
    refplan tui --port 7447      # another one

It opens a goals session as `refplan session` does (closed when it ends, or when it
dies: the session's owner token goes with it), shows the menu, the goal so far, the plan
of the goal being carried out with per-step status and the kb's changes as they happen.
Exit status: 0 quit, 1 no system, 2 bad arguments.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
)
from services.cli.exits import EXIT_OK

NAME = "tui"
HELP = "the terminal UI: goal menus, the plan with per-step status, kb changes as they happen"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_domain_argument(parser)
    parser.add_argument(
        "--vocabulary",
        type=Path,
        default=None,
        help="the world's vocabulary (default: domains/<kb's domain>/vocabulary.toml)",
    )
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from services.ui.live import LiveSession, world_words
    from services.ui.model import LiveModel
    from services.ui.tui import GoalApp

    try:
        bus = connect(args, NAME)
        with bus:
            words, world = world_words(bus, args.timeout, args.domain, args.vocabulary)
            model = LiveModel(words)
            live = LiveSession(bus, model, args.timeout, prefix="tui")
            live.start(world.revision)
            try:
                GoalApp(model, live).run()
            finally:
                live.close()
    except CommandError as error:
        return fail(NAME, error)
    return EXIT_OK
