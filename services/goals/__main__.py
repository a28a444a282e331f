"""`python -m services.goals`: goal-menu sessions over the bus, following the kb's world."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from services.goals.errors import GoalsError
from services.goals.service import GoalsService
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
    parser.add_argument("--name", default="goals", help="service name (default: %(default)s)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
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
        service = GoalsService(ctx.bus, table)
        service.start()
        service.catch_up(args.kb_timeout_s)
        ctx.ready()
        ctx.stop.wait()

    return run_service(args.name, serve)


if __name__ == "__main__":
    sys.exit(main())
