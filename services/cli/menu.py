"""`refplan menu`: formulate a goal by referring expressions, in a terminal or scripted.

Interactive (default): the same dialogue and text as `refplan session` (services.cli.
menu_prompt): the goal so far on top, then numbered entries; type a number or a label,
`b` for back, `a` for any, `q` to quit. Scripted: `--choose` (repeatable) takes entries by
index or label; with `--json` every menu state is printed as one JSON line (the first
before any choice), and the complete goal is included in the last one. A choice that is
not on the menu prints the valid entries (and the closest labels) and exits with status 2,
as do files that cannot be read or parsed.

The vocabulary defaults to `vocabulary.toml` beside the domain file, if there is one.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from schemas.goals import MenuView
from services.cli.exits import EXIT_USAGE
from services.cli.menu_prompt import ChoiceRefused, dialogue, line_reader
from services.cli.names import did_you_mean
from services.goals import ChoiceError, GoalMenu, GoalsError, Vocabulary
from services.goals.sessions import wire_view
from services.pddl import PddlError, load_domain, load_problem

NAME = "menu"
HELP = "formulate a goal by referring expressions (interactive, or scripted with --choose)"

EXIT_BAD_CHOICE = EXIT_USAGE
EXIT_BAD_INPUT = EXIT_USAGE  # a file that cannot be read or parsed is a bad argument (README)
VOCABULARY_FILE = "vocabulary.toml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--domain", required=True, type=Path, help="PDDL domain file")
    parser.add_argument("--problem", required=True, type=Path, help="PDDL problem file")
    parser.add_argument(
        "--vocabulary",
        type=Path,
        default=None,
        help=f"vocabulary TOML (default: {VOCABULARY_FILE} beside the domain)",
    )
    parser.add_argument(
        "--choose",
        action="append",
        default=[],
        metavar="ENTRY",
        help="take this entry (index or label); repeatable",
    )
    parser.add_argument(
        "--json", action="store_true", help="print each menu state as one JSON line and exit"
    )


def run(args: argparse.Namespace) -> int:
    try:
        session = open_session(args.domain, args.problem, args.vocabulary)
    except (PddlError, GoalsError) as error:
        print(f"refplan menu: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as error:
        print(f"refplan menu: cannot read {error.filename}: {error.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json:
        return run_scripted(session, args.choose, sys.stdout)
    for choice in args.choose:
        try:
            session.choose(choice)
        except ChoiceError as error:
            print(f"refplan menu: {choice_error_text(error, session)}", file=sys.stderr)
            return EXIT_BAD_CHOICE
    return run_interactive(session, sys.stdin, sys.stdout)


def choice_error_text(error: ChoiceError, session: GoalMenu) -> str:
    hint = did_you_mean(error.choice, session.menu.labels())
    return f"{error}" + (f"; {hint}" if hint and not error.choice.isdigit() else "")


def open_session(domain_path: Path, problem_path: Path, vocabulary_path: Path | None) -> GoalMenu:
    domain = load_domain(domain_path)
    problem = load_problem(problem_path, domain)
    if vocabulary_path is None and (domain_path.parent / VOCABULARY_FILE).is_file():
        vocabulary_path = domain_path.parent / VOCABULARY_FILE
    vocabulary = Vocabulary.load(vocabulary_path, domain) if vocabulary_path else None
    return GoalMenu(problem, vocabulary=vocabulary)


# --- scripted ---------------------------------------------------------------------------


def run_scripted(session: GoalMenu, choices: list[str], out: TextIO) -> int:
    print(json.dumps(menu_record(session, None), ensure_ascii=False), file=out)
    for choice in choices:
        try:
            session.choose(choice)
        except ChoiceError as error:
            print(f"refplan menu: {choice_error_text(error, session)}", file=sys.stderr)
            return EXIT_BAD_CHOICE
        print(json.dumps(menu_record(session, choice), ensure_ascii=False), file=out)
    return 0


def menu_record(session: GoalMenu, chosen: str | None) -> dict[str, Any]:
    """One menu state as a JSON-ready dict."""
    menu = session.menu
    record: dict[str, Any] = {
        "chosen": chosen,
        "title": menu.title,
        "formula": menu.formula,
        "complete": menu.complete,
        "entries": [
            {
                "index": e.index,
                "kind": e.kind.value,
                "label": e.label,
                "formula": e.formula,
                "words": e.words,
                "objects": list(e.objects),
            }
            for e in menu.entries
        ],
    }
    if session.is_complete:
        goal = session.goal()
        record["goal"] = {
            "action": goal.action,
            "pddl": goal.pddl,
            "arguments": [
                {
                    "parameter": a.parameter,
                    "objects": list(a.objects),
                    "formula": a.formula,
                    "words": a.words,
                    "open": a.open,
                }
                for a in goal.arguments
            ],
            "bindings": (
                [list(b) for b in goal.bindings]
                if goal.bindings is not None
                else goal.binding_count
            ),
            "binding_count": goal.binding_count,
            "facts": [str(f) for f in goal.compiled.facts],
        }
    return record


# --- interactive ------------------------------------------------------------------------


def view_of(session: GoalMenu) -> MenuView:
    """The session's menu as the goals service would show it (no session id, no kb)."""
    return wire_view(session)


class LocalMenu:
    """The dialogue's backend over a session in this process."""

    def __init__(self, session: GoalMenu) -> None:
        self.session = session

    def choose(self, entry: str) -> MenuView:
        return self._do(lambda: self.session.choose(entry))

    def back(self) -> MenuView:
        return self._do(self.session.back)

    def _do(self, change: Callable[[], object]) -> MenuView:
        try:
            change()
        except ChoiceError as error:
            raise ChoiceRefused(str(error)) from None
        return view_of(self.session)


def run_interactive(session: GoalMenu, inp: TextIO, out: TextIO) -> int:
    """The dialogue; a complete goal is printed with its number of candidate bindings."""
    view = dialogue(view_of(session), LocalMenu(session), line_reader(inp, out), out)
    if view is not None:
        goal = session.goal()
        shown = len(goal.bindings) if goal.bindings is not None else goal.binding_count
        print(f"candidate bindings: {shown}", file=out)
    return 0
