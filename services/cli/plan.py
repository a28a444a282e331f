"""`refplan plan`: ask the planner for a plan from the kb's current revision; run nothing.

    refplan plan "(= (position cup1) dining-table)"
    refplan plan --action drop --arg cup1 --arg dining-table

Exit status: 0 when there is a plan (or the goal already holds), 1 when the planner found
none (unsolvable, timeout, ...) or the system is not reachable, 2 for a goal that does not
fit the domain or the world.
"""

from __future__ import annotations

import argparse

import msgspec

from schemas.plans import PLANNER_PLAN, PlanOutcome, PlanRequest
from schemas.world import KB_QUERY, StateQuery
from services.cli.client import (
    EXIT_FAILED,
    EXIT_OK,
    EXIT_USAGE,
    CommandError,
    add_connection_arguments,
    add_domain_argument,
    connect,
    fail,
    load_world_domain,
    request,
)
from services.cli.goal_args import (
    GoalArgumentError,
    add_goal_arguments,
    check_goal_arguments,
    goal_from_args,
)
from services.cli.render import plan_text

NAME = "plan"
HELP = "plan a goal from the kb's current state (PDDL or --action/--arg), without running it"
PLANNER_DEFAULT_WAIT_S = 60.0  # the planner's own default limit is 30 s
_EXIT = {PlanOutcome.SOLVED: EXIT_OK, PlanOutcome.GOAL_HOLDS: EXIT_OK}


EXAMPLES = """\
examples:
  refplan plan "(= (position cup1) dining-table)"
  refplan plan --action drop --arg cup1 --arg dining-table
  refplan plan --action drop --arg ?f=shelf-right,dining-table --json

exit status: 0 a plan (or the goal holds already), 1 no plan or no system, 2 bad goal
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    add_goal_arguments(parser)
    parser.add_argument(
        "--time-limit-s",
        type=float,
        default=0.0,
        help="the planner's time limit (default: 0, the planner's configured one)",
    )
    parser.add_argument("--id", default="", help="goal id to tag the request with")
    parser.add_argument("--json", action="store_true", help="print the PlanReply as JSON")
    add_domain_argument(parser)
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        check_goal_arguments(args)  # before connecting: a usage error needs no system
        with connect(args, NAME) as bus:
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
            wait_s = (args.time_limit_s or PLANNER_DEFAULT_WAIT_S) + args.timeout
            reply = request(bus, PLANNER_PLAN, plan_request, "planner", wait_s)
    except GoalArgumentError as error:
        return fail(NAME, CommandError(str(error), EXIT_USAGE))
    except CommandError as error:
        return fail(NAME, error)
    if args.json:
        print(msgspec.json.encode(reply).decode())
    else:
        if goal.pddl:
            print(f"goal: {goal.pddl}")
        print(plan_text(reply))
    if reply.outcome is PlanOutcome.INVALID_GOAL:
        return EXIT_USAGE
    return _EXIT.get(reply.outcome, EXIT_FAILED)
