"""`refplan session`: formulate a goal on the running system's goals service, and hand it
to the executor.

Unlike `refplan menu` (which reads PDDL files), the session lives in the goals service and
follows the kb: its menu is built from the world as it is now, and rebased when it changes.

    refplan session                                  # interactive: type a number or label
    refplan session --choose drop --choose 2 --json  # scripted, one menu per JSON line
    refplan session --choose drop --choose 2 --submit --id g1   # ... then execute it
"""

from __future__ import annotations

import argparse
import queue
import sys
import uuid
from collections.abc import Callable

import msgspec

from schemas.goals import (
    GOALS_SESSION,
    MenuBack,
    MenuChoose,
    MenuClose,
    MenuOpen,
    MenuSubmit,
    MenuView,
)
from services.cli.client import (
    EXIT_FAILED,
    EXIT_OK,
    EXIT_USAGE,
    CommandError,
    add_connection_arguments,
    connect,
    fail,
    request,
)
from services.cli.goal import follow, print_events
from services.runtime.zenoh_bus import ZenohBus

NAME = "session"
HELP = "formulate a goal on the running goals service (follows the world); --submit runs it"
GOALS = "goals"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--choose",
        action="append",
        default=[],
        metavar="ENTRY",
        help="choose an entry by index or label (repeatable; no prompt then)",
    )
    parser.add_argument(
        "--submit", action="store_true", help="hand the complete goal to the executor and follow it"
    )
    parser.add_argument("--id", default="", help="the goal's id (default: cli-<random hex>)")
    parser.add_argument("--json", action="store_true", help="print each menu as a JSON line")
    add_connection_arguments(parser)


def view_text(view: MenuView) -> str:
    lines = [f"[{view.session_id} @ revision {view.revision}] {view.title}"]
    lines += [f"  dropped: {d}" for d in view.dropped]
    if view.complete and view.goal is not None:
        lines.append(f"  goal: {view.goal.pddl}")
    for index, entry in enumerate(view.entries):
        count = len(entry.objects)
        lines.append(f"  {index:>2}. {entry.label}" + (f"  ({count})" if count else ""))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        with connect(args, NAME) as bus:
            return _session(bus, args)
    except CommandError as error:
        return fail(NAME, error)


def _session(bus: ZenohBus, args: argparse.Namespace) -> int:
    def ask(message: object) -> MenuView:
        reply: MenuView = request(bus, GOALS_SESSION, message, GOALS, args.timeout)
        return reply

    def show(view: MenuView) -> None:
        print(msgspec.json.encode(view).decode() if args.json else view_text(view), flush=True)

    view = ask(MenuOpen())
    try:
        if args.choose:
            show(view)
            for entry in args.choose:
                view = ask(MenuChoose(session_id=view.session_id, entry=entry))
                show(view)
        else:
            view = _interactive(view, ask, show)
            if view is None:
                return EXIT_FAILED
        if not args.submit:
            return EXIT_OK
        if not view.complete:
            raise CommandError(f"the goal is not complete yet: {view.title}", EXIT_USAGE)
        goal_id = args.id or f"cli-{uuid.uuid4().hex[:8]}"
        events: queue.Queue[object] = queue.Queue()
        follow(bus, goal_id, events)
        ask(MenuSubmit(session_id=view.session_id, goal_id=goal_id))
        print(f"{goal_id} submitted: {view.goal.pddl if view.goal else ''}", file=sys.stderr)
        return print_events(goal_id, events, 0.0, args.json)
    finally:
        ask(MenuClose(session_id=view.session_id))


def _interactive(
    view: MenuView, ask: Callable[[object], MenuView], show: Callable[[MenuView], None]
) -> MenuView | None:
    """Prompt until the goal is complete; None if the user quits."""
    while True:
        show(view)
        if view.complete:
            return view
        try:
            line = input("choice (number or label, b = back, q = quit): ").strip()
        except EOFError:
            return None
        if line in ("q", "quit"):
            return None
        try:
            message = (
                MenuBack(session_id=view.session_id)
                if line in ("b", "back")
                else MenuChoose(session_id=view.session_id, entry=line)
            )
            view = ask(message)
        except CommandError as error:
            print(error, file=sys.stderr)
