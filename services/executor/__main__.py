"""`python -m services.executor`: plans goals, dispatches skills, monitors, replans."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from services.executor.deadlines import BudgetError, SkillBudgets
from services.executor.service import DEFAULT_ROBOT, ExecutorService
from services.pddl import PddlError, load_domain, load_problem
from services.runtime.lifecycle import ServiceContext, run_service


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.executor",
        description="Execute goals: plan with the planner, dispatch each step as a skill call, "
        "check preconditions and effects against the kb, replan the same goal "
        "when the world breaks the plan.",
    )
    parser.add_argument("--domain", type=Path, required=True)
    parser.add_argument(
        "--problem",
        type=Path,
        required=True,
        help="a problem of the scenario (its objects; the state comes from the kb)",
    )
    parser.add_argument(
        "--run-dir",
        type=Path,
        help="the run's folder: the active goal is kept there across restarts",
    )
    parser.add_argument("--max-replans", type=int, default=10, help="(default: %(default)s)")
    parser.add_argument(
        "--plan-timeout-s",
        type=float,
        default=60.0,
        help="wait this long for one plan reply (default: %(default)s)",
    )
    parser.add_argument(
        "--skill-deadline",
        action="append",
        default=[],
        metavar="ACTION=SECONDS",
        help="sim seconds a skill of ACTION may take before it is cancelled and its step "
        "replanned; *=SECONDS for every other action (default: *=30)",
    )
    parser.add_argument(
        "--robot",
        default=DEFAULT_ROBOT,
        help="the service name of the robot, whose health token is watched (default: %(default)s)",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        problem = load_problem(args.problem, load_domain(args.domain))
        budgets = SkillBudgets.parse(args.skill_deadline)
    except (PddlError, BudgetError) as error:
        print(f"executor: error: {error}", file=sys.stderr)
        return 2

    def serve(ctx: ServiceContext) -> None:
        service = ExecutorService(
            ctx.bus,
            problem,
            run_dir=args.run_dir,
            max_replans=args.max_replans,
            plan_timeout_s=args.plan_timeout_s,
            budgets=budgets,
            robot=args.robot,
        )
        ctx.at_close(service.stop)
        service.start()
        while not service.world.fetch() and not ctx.stop.wait(0.2):
            pass  # the kb starts before the executor in every stack; this covers restarts
        service.resume()
        ctx.ready()
        ctx.stop.wait()

    return run_service("executor", serve)


if __name__ == "__main__":
    sys.exit(main())
