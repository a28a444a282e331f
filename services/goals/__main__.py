"""`python -m services.goals`: goal-menu sessions over the bus, following the kb's world."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from services.goals.errors import GoalsError
from services.goals.service import DEFAULT_CHECK_BUDGET_S, GoalsService
from services.goals.sessions import DEFAULT_MAX_SESSIONS, SessionTable
from services.goals.vocabulary import Vocabulary
from services.pddl import PddlError, load_domain, load_problem
from services.runtime.lifecycle import ServiceContext, run_service

VOCABULARY_FILE = "vocabulary.toml"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.goals",
        description="Goal-menu sessions by referring expressions (goals/session): open, "
        "choose, back, close; each session's menu is published on goals/menu/<id> and "
        "rebased onto every new kb revision.",
    )
    parser.add_argument("--domain", type=Path, required=True, help="domain.pddl")
    parser.add_argument(
        "--problem",
        type=Path,
        required=True,
        help="a problem of the scenario (its objects; states come from the kb)",
    )
    parser.add_argument(
        "--vocabulary",
        type=Path,
        help=f"how objects and relations are named (default: {VOCABULARY_FILE} beside the "
        "domain, if there is one; else the names themselves)",
    )
    parser.add_argument(
        "--max-sessions",
        type=int,
        default=DEFAULT_MAX_SESSIONS,
        metavar="N",
        help="sessions open at a time (default: %(default)s)",
    )
    parser.add_argument(
        "--kb-timeout-s",
        type=float,
        default=2.0,
        help="how long to wait at start for the kb's state (default: %(default)s)",
    )
    parser.add_argument(
        "--check-budget-s",
        type=float,
        default=DEFAULT_CHECK_BUDGET_S,
        metavar="S",
        help="CPU seconds of planner search to check each complete goal before it may be "
        "submitted; one not decided within them is offered as undecided "
        "(default: %(default)s)",
    )
    parser.add_argument("--name", default="goals", help="service name (default: %(default)s)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if not (math.isfinite(args.check_budget_s) and args.check_budget_s > 0):
        print(
            f"goals: error: --check-budget-s must be a positive number of seconds, "
            f"got {args.check_budget_s!r}",
            file=sys.stderr,
        )
        return 2
    vocabulary_path = args.vocabulary
    if vocabulary_path is None and (args.domain.parent / VOCABULARY_FILE).is_file():
        vocabulary_path = args.domain.parent / VOCABULARY_FILE
    try:
        domain = load_domain(args.domain)
        problem = load_problem(args.problem, domain)
        vocabulary = Vocabulary.load(vocabulary_path, domain) if vocabulary_path else None
    except (PddlError, GoalsError) as error:
        print(f"goals: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"goals: error: cannot read {error.filename}: {error.strerror}", file=sys.stderr)
        return 2

    def serve(ctx: ServiceContext) -> None:
        table = SessionTable(problem, vocabulary, max_sessions=args.max_sessions)
        service = GoalsService(ctx.bus, table, check_budget_s=args.check_budget_s)
        service.start()
        service.catch_up(args.kb_timeout_s)
        ctx.ready()
        ctx.stop.wait()

    return run_service(args.name, serve)


if __name__ == "__main__":
    sys.exit(main())
