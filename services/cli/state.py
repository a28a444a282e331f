"""`refplan state`: the kb's world state, one fact per line in PDDL syntax.

`--predicate position --arg cup1` shows only the facts matching the pattern (an `--arg`
of `_` matches any value, as an empty one does on the wire). A predicate or an object
that does not exist is an error with the closest known names (not an empty answer). Fluents print as
`(= (position cup1) shelf-left)`; the function names come from the domain file
(`--domain`, or `domains/<domain>/domain.pddl` of the repository); without it the facts
print as atoms, with a warning.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import msgspec

from schemas.world import KB_QUERY, StateQuery, WorldState
from services.cli.client import (
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.exits import EXIT_OK, EXIT_USAGE
from services.cli.names import unknown
from services.cli.render import fact_text
from services.pddl import Domain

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
        return fail(NAME, CommandError("--arg needs --predicate", EXIT_USAGE))
    query = StateQuery(
        predicate=args.predicate, args=tuple("" if a == ANY_VALUE else a for a in args.arg)
    )
    try:
        bus = connect(args, NAME)
        with bus:
            world = request(bus, KB_QUERY, StateQuery(), "kb", args.timeout)
            domain = _domain(world, args.domain)
            if query.predicate:
                check_query(query, world, domain)
                world = request(bus, KB_QUERY, query, "kb", args.timeout)
    except CommandError as error:
        return fail(NAME, error)
    if args.json:
        print(msgspec.json.encode(world).decode())
        return EXIT_OK
    print(state_text(world, set(domain.functions) if domain else set()))
    return EXIT_OK


def _domain(world: WorldState, given: Path | None) -> Domain | None:
    try:
        return load_world_domain(world.domain, given)
    except CommandError as error:
        print(f"refplan {NAME}: warning: {error}; fluents shown as atoms", file=sys.stderr)
        return None


def check_query(query: StateQuery, world: WorldState, domain: Domain | None) -> None:
    """A pattern that can match: a predicate or function of the domain (when it is known),
    at most its number of arguments (a function's value counts as one), each a name of the
    world; CommandError (EXIT_USAGE) with the closest known names otherwise. A pattern
    that merely matches nothing now is fine: it prints 0 facts."""
    if domain is not None:
        arities = {p.name: p.arity for p in domain.predicates.values()}
        arities |= {f.name: f.arity + 1 for f in domain.functions.values()}
        arity = arities.get(query.predicate)
        if arity is None:
            raise CommandError(unknown("predicate or function", query.predicate, arities), 2)
        if len(query.args) > arity:
            raise CommandError(
                f"{query.predicate} has {arity} argument(s)"
                f"{' (with its value)' * (query.predicate in domain.functions)}, "
                f"got {len(query.args)} --arg",
                EXIT_USAGE,
            )
    for arg in query.args:
        if arg and arg not in world.objects:
            raise CommandError(f"--arg {arg!r}: {unknown('object', arg, world.objects)}", 2)


def state_text(world: WorldState, functions: set[str]) -> str:
    lines = [
        f"revision {world.revision} of {world.problem} ({world.domain}): "
        f"{len(world.facts)} fact{'s' * (len(world.facts) != 1)}"
    ]
    lines += [fact_text(f, functions) for f in world.facts]
    return "\n".join(lines)
