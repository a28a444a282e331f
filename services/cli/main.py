"""The `refplan` command: one subcommand per module of this package.

Each command module exposes `NAME` (its module name), `HELP`, `add_arguments(parser)` and
`run(args) -> int`. A module is listed in `COMMANDS` only once the command works end to end.
Only the module of the command being run is imported (a command starts fast and does not
depend on the others); `refplan --help` imports them all to list them.

Rules every command gets here, once:
    - Help is plain text: reST/markdown markup of module docstrings (``code``,
      :mod:`name`, **bold**) is taken out of every --help, subcommands' included.
    - Exit codes: 0 done, 1 the system is not reachable or did not do it, 2 bad
      arguments, 130 interrupted (Ctrl-C), 141 the reader of our output went away
      (`refplan watch | head`: a closed pipe is the reader's choice, not an error, and
      prints no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import os
import re
import sys
from collections.abc import Callable, Sequence

from services.cli.exits import EXIT_BROKEN_PIPE, EXIT_INTERRUPTED

COMMANDS: tuple[str, ...] = (
    "up",
    "run",
    "status",
    "gen",
    "inspect",
    "menu",
    "bench",
    "state",
    "plan",
    "goal",
    "watch",
    "disturb",
    "replay",
    "session",
    "tui",
    "ui",
)
PACKAGE = "refplan"

# ``code`` and :role:`target` (reST), **bold** (markdown/reST); the text inside stays.
_MARKUP = re.compile(r"``(.+?)``|:[a-z]+:`~?(.+?)`|\*\*(.+?)\*\*", re.DOTALL)


def plain(text: str) -> str:
    """`text` without reST/markdown inline markup."""
    return _MARKUP.sub(lambda m: next(g for g in m.groups() if g is not None), text)


class PlainParser(argparse.ArgumentParser):
    """An ArgumentParser whose help and usage are plain text. Subparsers are made of the
    parent's class, so every subcommand's parser is one too."""

    def format_help(self) -> str:
        return plain(super().format_help())

    def format_usage(self) -> str:
        return plain(super().format_usage())


def version() -> str:
    """The installed package's version (pyproject.toml); 'unknown' when run from a
    checkout that was never installed."""
    try:
        return importlib.metadata.version(PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        return "unknown (not installed: pip install -e .)"


def build_parser(selected: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `selected`, only that command's module is imported."""
    parser = PlainParser(
        prog="refplan",
        description="Closed-loop robot task planning from referring-expression goal menus.",
    )
    parser.add_argument("--version", action="version", version=f"refplan {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module_name in COMMANDS:
        if selected is not None and module_name != selected:
            sub.add_parser(module_name)
            continue
        module = importlib.import_module(f"services.cli.{module_name}")
        cmd = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    selected = next((a for a in argv if not a.startswith("-")), None)
    try:
        args = build_parser(selected if selected in COMMANDS else None).parse_args(argv)
        command: Callable[[argparse.Namespace], int] = args._run
        return int(command(args))
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE


def _silence_stdout() -> None:
    """Point stdout at /dev/null: the interpreter flushes it once more at exit, and a
    flush into the closed pipe would print the error we just handled."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a file (captured in tests)
        pass
    finally:
        os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
