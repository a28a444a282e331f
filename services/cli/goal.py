"""`refplan goal`: give the executor a goal and follow it to its end.

    refplan goal "(= (position cup1) dining-table)"
    refplan goal --action drop --arg cup1 --arg dining-table
    refplan goal --cancel cli-3f2a9c1e

The events of the goal (plan, steps, replans, the end) print one per line until
GoalReached (exit 0), GoalFailed or GoalCancelled (exit 1). With `--no-wait` the command
ends once the executor has accepted the goal. Ctrl-C stops following, not the goal.
If the executor's liveliness token goes away while following, the command ends (exit 1):
a restarted executor takes its goal up again, and `refplan watch` shows how it goes on.
"""

from __future__ import annotations

import argparse
import queue
import sys
import time
import uuid

import msgspec

from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    CancelGoal,
    ExecutionEvent,
    GoalReached,
    SubmitGoal,
)
from schemas.health import HEALTH
from schemas.world import KB_QUERY, StateQuery
from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.exits import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from services.cli.goal_args import (
    GoalArgumentError,
    add_goal_arguments,
    check_goal_arguments,
    goal_from_args,
)
from services.cli.render import TERMINAL_EVENTS, event_text, goal_text
from services.pddl import Domain
from services.runtime.bus import Bus

NAME = "goal"
HELP = "submit a goal to the executor (PDDL or --action/--arg) and follow it; or --cancel ID"
EXECUTOR = "executor"
_GONE = object()  # queued when the executor's token disappears


EXAMPLES = """\
examples:
  refplan goal "(= (position cup1) dining-table)"
  refplan goal --action drop --arg cup1 --arg dining-table --id g1
  refplan goal --action drop --arg ?f=shelf-right,dining-table --no-wait
  refplan goal --cancel g1

exit status: 0 goal reached (or accepted, with --no-wait), 1 failed, cancelled or no
system, 2 bad arguments
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    add_goal_arguments(parser)
    parser.add_argument("--id", default="", help="the goal's id (default: cli-<random hex>)")
    parser.add_argument(
        "--no-wait", action="store_true", help="end once the executor accepted the goal"
    )
    parser.add_argument(
        "--wait-s",
        type=float,
        default=0.0,
        metavar="S",
        help="follow at most S seconds, then exit 1 (default: 0, until the goal ends)",
    )
    parser.add_argument("--cancel", default="", metavar="ID", help="cancel the goal ID instead")
    parser.add_argument("--json", action="store_true", help="print each event as a JSON line")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        if args.cancel:
            if args.goal or args.action:
                raise GoalArgumentError("--cancel takes no goal")
            return cancel(args)
        check_goal_arguments(args)  # before connecting: a usage error needs no system
        return submit(args)
    except GoalArgumentError as error:
        return fail(NAME, CommandError(str(error), EXIT_USAGE))
    except CommandError as error:
        return fail(NAME, error)


def cancel(args: argparse.Namespace) -> int:
    bus = connect(args, NAME)
    with bus:
        request(bus, EXECUTOR_GOAL, CancelGoal(goal_id=args.cancel), EXECUTOR, args.timeout)
    print(f"{args.cancel} cancel accepted")
    return EXIT_OK


def submit(args: argparse.Namespace) -> int:
    goal_id = args.id or f"cli-{uuid.uuid4().hex[:8]}"
    bus = connect(args, NAME)
    with bus:
        world = request(bus, KB_QUERY, StateQuery(), "kb", args.timeout)
        goal = goal_from_args(args, _domain(world.domain, args), world.objects)
        events: queue.Queue[object] = queue.Queue()
        if not args.no_wait:
            follow(bus, goal_id, events)
        request(bus, EXECUTOR_GOAL, SubmitGoal(goal=goal, goal_id=goal_id), EXECUTOR, args.timeout)
        print(
            f"{goal_id} accepted: {goal_text(goal)}", file=sys.stderr if args.json else sys.stdout
        )
        if args.no_wait:
            return EXIT_OK
        return follow_to_end(NAME, goal_id, events, args.wait_s, args.json)


def _domain(name: str, args: argparse.Namespace) -> Domain | None:
    """The world's domain; an action goal needs it, a PDDL goal only has its names
    checked with it (without it the executor still checks them)."""
    try:
        return load_world_domain(name, args.domain)
    except CommandError:
        if args.action:
            raise
        return None


def follow(bus: Bus, goal_id: str, events: queue.Queue[object]) -> None:
    """Queue this goal's events, and `_GONE` when the executor's token disappears."""

    def on_event(message: ExecutionEvent, _key: str) -> None:
        if message.goal_id == goal_id:
            events.put(message)

    def on_token(_key: str, alive: bool) -> None:
        if not alive:
            events.put(_GONE)

    bus.subscribe(EXECUTOR_EVENTS, on_event)
    bus.watch_tokens(bus.key(HEALTH, EXECUTOR), on_token)


def follow_to_end(
    command: str, goal_id: str, events: queue.Queue[object], wait_s: float, as_json: bool
) -> int:
    """`print_events`; Ctrl-C stops following (the goal goes on, and says how to cancel)."""
    try:
        return print_events(goal_id, events, wait_s, as_json)
    except KeyboardInterrupt:
        print(
            f"refplan {command}: stopped following {goal_id}; it goes on "
            f"(refplan goal --cancel {goal_id})",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED


def print_events(goal_id: str, events: queue.Queue[object], wait_s: float, as_json: bool) -> int:
    """Print events until the goal ends; the exit status says how it ended."""
    deadline = time.monotonic() + wait_s if wait_s else None
    while True:
        timeout = None if deadline is None else max(0.0, deadline - time.monotonic())
        try:
            item = events.get(timeout=timeout)
        except queue.Empty:
            print(f"refplan {NAME}: {goal_id} still running after {wait_s:g} s", file=sys.stderr)
            return EXIT_FAILED
        if item is _GONE:
            print(
                f"refplan {NAME}: the executor went away while running {goal_id}", file=sys.stderr
            )
            return EXIT_FAILED
        assert isinstance(item, ExecutionEvent)
        print(msgspec.json.encode(item).decode() if as_json else event_text(item), flush=True)
        if isinstance(item.event, TERMINAL_EVENTS):
            return EXIT_OK if isinstance(item.event, GoalReached) else EXIT_FAILED
