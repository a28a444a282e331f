"""`refplan status`: each service of the running stack with health, pid and restarts."""

from __future__ import annotations

import argparse
import os

import msgspec
import zenoh

from schemas.supervisor import SUPERVISOR_STATUS, SupervisorStatus
from services.runtime.bus import RequestError
from services.runtime.config import DEFAULT_PORT, ROUTER_ENV, endpoint, zenoh_config_json
from services.runtime.zenoh_bus import ZenohBus

NAME = "status"
HELP = "show each service of the running stack: health, pid, restart count"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--port",
        type=int,
        default=None,
        help=f"router port on 127.0.0.1 (default: ${ROUTER_ENV} or {DEFAULT_PORT})",
    )
    parser.add_argument("--namespace", default="default", help="key prefix (default: %(default)s)")
    parser.add_argument(
        "--timeout",
        type=float,
        default=3.0,
        metavar="S",
        help="seconds to wait for the supervisor (default: %(default)s)",
    )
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
    router = (
        endpoint(args.port) if args.port else os.environ.get(ROUTER_ENV, endpoint(DEFAULT_PORT))
    )
    config = zenoh_config_json(
        mode="client", connect=[router], connect_timeout_ms=int(args.timeout * 1000)
    )
    try:
        bus = ZenohBus(config, namespace=args.namespace, service="cli-status")
    except zenoh.ZError:
        print(f"refplan status: no router on {router}: is `refplan up` running?")
        return 1
    with bus:
        try:
            status = bus.request(
                SUPERVISOR_STATUS, SUPERVISOR_STATUS.type(), timeout_s=args.timeout
            )
        except RequestError as error:
            print(
                f"refplan status: no supervisor answered on {router} "
                f"(namespace {args.namespace!r}): {error.reply.detail}"
            )
            return 1
    print(msgspec.json.encode(status).decode() if args.json else format_status(status))
    return 0
