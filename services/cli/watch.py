"""`refplan watch`: live execution events (and kb deltas with `--deltas`), one line each,
and HPN's plan tree with `--tree` (an outline of its levels, each time one is published
on `planner/tree`), until Ctrl-C (or `--count` messages).

"watching ..." goes to stderr once the subscriptions are declared, so a script can tell
when nothing more will be missed. Deltas print their facts in PDDL syntax when the
domain file can be found (from `--domain` or the kb's domain); otherwise as atoms.
"""

from __future__ import annotations

import argparse
import queue
import sys

import msgspec

from schemas.execution import EXECUTOR_EVENTS, ExecutionEvent
from schemas.plantree import PLANNER_TREE, PlanTree
from schemas.world import KB_DELTA, KB_QUERY, StateQuery, WorldDelta
from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.exits import EXIT_INTERRUPTED, EXIT_OK
from services.cli.render import delta_text, event_text, tree_text
from services.runtime.zenoh_bus import ZenohBus

NAME = "watch"
HELP = "print execution events (kb deltas with --deltas, HPN's plan tree with --tree) live"


EXAMPLES = """\
examples:
  refplan watch
  refplan watch --deltas --goal g1
  refplan watch --json --count 10
  refplan watch --tree
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--deltas", action="store_true", help="also print kb deltas")
    parser.add_argument(
        "--tree", action="store_true", help="also print HPN's plan tree at each change"
    )
    parser.add_argument("--goal", default="", metavar="ID", help="only the events of goal ID")
    parser.add_argument(
        "--count",
        type=int,
        default=0,
        metavar="N",
        help="stop after N messages (default: never)",
    )
    parser.add_argument("--json", action="store_true", help="print each message as a JSON line")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        bus = connect(args, NAME)
        with bus:
            functions = delta_functions(bus, args) if args.deltas and not args.json else set()
            lines: queue.Queue[str] = queue.Queue()
            subscribe(bus, args, functions, lines)
            topics = "execution events" + (" and kb deltas" if args.deltas else "")
            topics += " and plan trees" if args.tree else ""
            print(f"watching {topics} via {bus.router}; Ctrl-C to stop", file=sys.stderr)  # type: ignore[attr-defined]
            printed = 0
            while not args.count or printed < args.count:
                print(lines.get(), flush=True)
                printed += 1
    except CommandError as error:
        return fail(NAME, error)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    return EXIT_OK


def subscribe(
    bus: ZenohBus, args: argparse.Namespace, functions: set[str], lines: queue.Queue[str]
) -> None:
    def on_event(message: ExecutionEvent, _key: str) -> None:
        if not args.goal or message.goal_id == args.goal:
            lines.put(msgspec.json.encode(message).decode() if args.json else event_text(message))

    def on_delta(delta: WorldDelta, _key: str) -> None:
        lines.put(
            msgspec.json.encode(delta).decode() if args.json else delta_text(delta, functions)
        )

    def on_tree(tree: PlanTree, _key: str) -> None:
        if not args.goal or tree.goal_id == args.goal:
            lines.put(msgspec.json.encode(tree).decode() if args.json else tree_text(tree))

    bus.subscribe(EXECUTOR_EVENTS, on_event)
    if args.deltas:
        bus.subscribe(KB_DELTA, on_delta)
    if args.tree:
        bus.subscribe(PLANNER_TREE, on_tree)


def delta_functions(bus: ZenohBus, args: argparse.Namespace) -> set[str]:
    """The domain's function names, so deltas print fluents as `(= (f a) v)`."""
    try:
        name = None
        if args.domain is None:
            name = request(bus, KB_QUERY, StateQuery(), "kb", args.timeout).domain
        return set(load_world_domain(name, args.domain).functions)
    except CommandError as error:
        print(f"refplan {NAME}: warning: {error}; facts shown as atoms", file=sys.stderr)
        return set()
