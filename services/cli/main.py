"""The `refplan` command: one subcommand per module of this package.

Each command module exposes `NAME` (its module name), `HELP`, `add_arguments(parser)` and
`run(args) -> int`. A module is listed in `COMMANDS` only once the command works end to end.
Only the module of the command being run is imported (a command starts fast and does not
depend on the others); `refplan --help` imports them all to list them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

COMMANDS: tuple[str, ...] = (
    "up",
    "status",
    "gen",
    "inspect",
    "menu",
    "bench",
    "state",
    "plan",
    "goal",
    "watch",
    "replay",
    "session",
)


def build_parser(selected: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `selected`, only that command's module is imported."""
    parser = argparse.ArgumentParser(
        prog="refplan",
        description="Closed-loop robot task planning from referring-expression goal menus.",
    )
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
    args = build_parser(selected if selected in COMMANDS else None).parse_args(argv)
    try:
        return int(args._run(args))
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
