"""`refplan state`: the kb's world state, one fact per line in PDDL syntax.

`--predicate position --arg cup1` shows only the facts matching the pattern (an `--arg`
of `_` matches any value, as an empty one does on the wire). Fluents print as
`(= (position cup1) shelf-left)`; the function names come from the domain file
(`--domain`, or `domains/<domain>/domain.pddl` of the repository); without it the facts
print as atoms, with a warning.
"""

from __future__ import annotations

import argparse
import sys

import msgspec

from schemas.world import KB_QUERY, StateQuery, WorldState
from services.cli.client import (
    EXIT_OK,
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.render import fact_text

NAME = "state"
HELP = "print the kb's world state: revision and facts (optionally only those matching)"
ANY_VALUE = "_"


EXAMPLES = """\
examples:
  refplan state
  refplan state --predicate position --arg cup1
  refplan state --predicate in --arg _ --arg pantry --json
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--predicate", default="", help="only facts of this predicate/function")
    parser.add_argument(
        "--arg",
        action="append",
        default=[],
        metavar="A",
        help=f"with --predicate: the next argument must be A ({ANY_VALUE}: any); repeatable",
    )
    parser.add_argument("--json", action="store_true", help="print the WorldState as JSON")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    if args.arg and not args.predicate:
        return fail(NAME, CommandError("--arg needs --predicate", 2))
    query = StateQuery(
        predicate=args.predicate, args=tuple("" if a == ANY_VALUE else a for a in args.arg)
    )
    try:
        bus = connect(args, NAME)
        with bus:
            world = request(bus, KB_QUERY, query, "kb", args.timeout)
    except CommandError as error:
        return fail(NAME, error)
    if args.json:
        print(msgspec.json.encode(world).decode())
        return EXIT_OK
    try:
        functions = set(load_world_domain(world.domain, args.domain).functions)
    except CommandError as error:
        print(f"refplan {NAME}: warning: {error}; fluents shown as atoms", file=sys.stderr)
        functions = set()
    print(state_text(world, functions))
    return EXIT_OK


def state_text(world: WorldState, functions: set[str]) -> str:
    lines = [
        f"revision {world.revision} of {world.problem} ({world.domain}): "
        f"{len(world.facts)} fact{'s' * (len(world.facts) != 1)}"
    ]
    lines += [fact_text(f, functions) for f in world.facts]
    return "\n".join(lines)
