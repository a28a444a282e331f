"""`refplan status`: each service of the running stack with health, pid and restarts."""

from __future__ import annotations

import argparse

import msgspec

from schemas.supervisor import SUPERVISOR_STATUS, SupervisorStatus
from services.cli.client import CommandError, add_connection_arguments, connect, fail
from services.cli.client import request as typed_request
from services.cli.exits import EXIT_OK

NAME = "status"
HELP = "show each service of the running stack: health, pid, restart count"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_connection_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the status as JSON")


def format_status(status: SupervisorStatus) -> str:
    rows = [("SERVICE", "STATE", "PID", "RESTARTS", "LAST EXIT")]
    for s in status.services:
        last = "" if s.last_exit_code is None else str(s.last_exit_code)
        rows.append((s.name, s.state.value, str(s.pid or "-"), str(s.restarts), last))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [f"stack {status.stack}, run {status.run_id}, supervisor pid {status.pid}"]
    lines += [
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip() for r in rows
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        with connect(args, NAME) as bus:
            status = typed_request(
                bus, SUPERVISOR_STATUS, SUPERVISOR_STATUS.type(), "supervisor", args.timeout
            )
    except CommandError as error:
        # On stdout, as before the shared client plumbing (tests/supervisor read it there).
        return fail(NAME, error)
    print(msgspec.json.encode(status).decode() if args.json else format_status(status))
    return EXIT_OK
