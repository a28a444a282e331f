"""`refplan plan`: ask the planner for a plan from the kb's current revision; run nothing.

    refplan plan "(= (position cup1) dining-table)"
    refplan plan --action drop --arg cup1 --arg dining-table

Exit status: 0 when there is a plan (or the goal already holds), 1 when the planner found
none (unsolvable, timeout, ...) or the system is not reachable, 2 for a goal that does not
fit the domain or the world.
"""

from __future__ import annotations

import argparse
import math
from typing import assert_never

import msgspec

from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanRequest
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
from services.cli.exits import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from services.cli.goal_args import (
    GoalArgumentError,
    add_goal_arguments,
    check_goal_arguments,
    goal_from_args,
)
from services.cli.render import goal_text, plan_text
from services.pddl.fast_downward import MAX_TIME_LIMIT_S, wall_deadline_s

NAME = "plan"
HELP = "plan a goal from the kb's current state (PDDL or --action/--arg), without running it"
PLANNER_DEFAULT_LIMIT_S = 60.0  # above the planner's own default, 30 s


EXAMPLES = """\
examples:
  refplan plan "(= (position cup1) dining-table)"
  refplan plan --action drop --arg cup1 --arg dining-table
  refplan plan --action drop --arg ?f=shelf-right,dining-table --json

exit status: 0 a plan (or the goal holds already), 1 no plan or no system, 2 bad goal
"""


def _time_limit(text: str) -> float:
    """0 (the planner's default) or seconds up to the most any planner allows; the
    planner's own maximum may be lower (it says so)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 <= value <= MAX_TIME_LIMIT_S):
        raise argparse.ArgumentTypeError(
            f"expected 0 (the planner's default) or seconds in (0, {MAX_TIME_LIMIT_S:g}], "
            f"got {text!r}"
        )
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    add_goal_arguments(parser)
    parser.add_argument(
        "--time-limit-s",
        type=_time_limit,
        default=0.0,
        metavar="S",
        help="CPU seconds the planner may search (default: 0, the planner's configured "
        "limit; the planner refuses more than its maximum)",
    )
    parser.add_argument("--id", default="", help="goal id to tag the request with")
    parser.add_argument("--json", action="store_true", help="print the PlanReply as JSON")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        check_goal_arguments(args)  # before connecting: a usage error needs no system
        bus = connect(args, NAME)
        with bus:
            world = request(bus, KB_QUERY, StateQuery(), "kb", args.timeout)
            domain = load_world_domain(world.domain, args.domain) if args.action else None
            goal = goal_from_args(args, domain, world.objects)
            plan_request = PlanRequest(
                domain=world.domain,
                revision=world.revision,
                goal=goal,
                goal_id=args.id,
                time_limit_s=args.time_limit_s,
                stamp_ns=world.stamp_ns,
            )
            # The planner answers by its wall deadline for the limit at the latest.
            limit_s = args.time_limit_s or PLANNER_DEFAULT_LIMIT_S
            wait_s = wall_deadline_s(limit_s) + args.timeout
            reply = request(bus, PLANNER_PLAN, plan_request, "planner", wait_s)
    except GoalArgumentError as error:
        return fail(NAME, CommandError(str(error), EXIT_USAGE))
    except CommandError as error:
        return fail(NAME, error)
    if args.json:
        print(msgspec.json.encode(reply).decode())
    else:
        print(f"goal: {goal_text(goal)}")
        print(plan_text(reply))
    return exit_code_of(reply.outcome)


def exit_code_of(outcome: PlanOutcome) -> int:
    """0 for a plan (or nothing to do), 2 for a goal that does not fit, 1 for no plan."""
    match outcome:
        case PlanOutcome.SOLVED | PlanOutcome.GOAL_HOLDS:
            return EXIT_OK
        case PlanOutcome.INVALID_GOAL:
            return EXIT_USAGE
        case (
            PlanOutcome.UNSOLVABLE
            | PlanOutcome.SEARCH_INCOMPLETE
            | PlanOutcome.TIMEOUT
            | PlanOutcome.OUT_OF_MEMORY
            | PlanOutcome.ERROR
        ):
            return EXIT_FAILED
        case unreachable:
            assert_never(unreachable)
