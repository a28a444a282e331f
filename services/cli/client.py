"""What every bus-client command shares: the router to connect to, a finite connect
timeout, typed requests, and exit codes.

Rules
    - The router is `--port` on 127.0.0.1 if given, else $REFPLAN_ROUTER, else the default
      port. A command never waits forever for it: `Unreachable` names the router.
    - Exit codes: 0 done, 1 the system is not reachable or did not do it, 2 bad arguments
      (including a request the service refused as invalid).
    - A command's error goes to stderr as `refplan <command>: <what went wrong, where>`.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import zenoh

from schemas.base import Topic
from schemas.errors import ErrorCode
from services.runtime.bus import RequestError
from services.runtime.config import DEFAULT_PORT, ROUTER_ENV, endpoint, zenoh_config_json
from services.runtime.zenoh_bus import ZenohBus

if TYPE_CHECKING:
    from services.pddl import Domain

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
_DOMAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")

# Refusals that mean the caller asked for something wrong, not that the system is down.
_CALLER_ERRORS = frozenset({ErrorCode.INVALID, ErrorCode.MALFORMED, ErrorCode.NOT_FOUND})


class CommandError(Exception):
    """A command cannot go on; `exit_code` says why (EXIT_FAILED or EXIT_USAGE)."""

    def __init__(self, message: str, exit_code: int = EXIT_FAILED) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def add_connection_arguments(parser: argparse.ArgumentParser, timeout_s: float = 3.0) -> None:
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
        default=timeout_s,
        metavar="S",
        help="seconds to wait for the router and for each service's answer (default: %(default)s)",
    )


def router_endpoint(port: int | None) -> str:
    return endpoint(port) if port else os.environ.get(ROUTER_ENV, endpoint(DEFAULT_PORT))


def connect(args: argparse.Namespace, command: str) -> ZenohBus:
    """A client session to the router; CommandError if none answers within `--timeout`."""
    router = router_endpoint(args.port)
    config = zenoh_config_json(
        mode="client", connect=[router], connect_timeout_ms=int(args.timeout * 1000)
    )
    try:
        bus = ZenohBus(config, namespace=args.namespace, service=f"cli-{command}")
    except zenoh.ZError:
        raise CommandError(f"no router on {router}: is `refplan up` running?") from None
    bus.router = router  # type: ignore[attr-defined]
    return bus


def request(bus: ZenohBus, topic: Topic, message: Any, service: str, timeout_s: float) -> Any:
    """`bus.request`, with a refusal or silence turned into a CommandError that names
    the service, the key and the router."""
    try:
        return bus.request(topic, message, timeout_s=timeout_s)
    except RequestError as error:
        reply = error.reply
        where = f"{bus.key(topic)} via {getattr(bus, 'router', '?')}"
        if reply.code is ErrorCode.TIMEOUT:
            raise CommandError(
                f"{service} timed out: no reply on {where} within {timeout_s:g} s"
            ) from None
        if reply.code is ErrorCode.UNAVAILABLE:
            raise CommandError(f"no {service} answered on {where} ({reply.detail})") from None
        code = EXIT_USAGE if reply.code in _CALLER_ERRORS else EXIT_FAILED
        raise CommandError(
            f"{service} refused ({reply.code.value}): {reply.detail}", code
        ) from None


def fail(command: str, error: CommandError, stream: TextIO | None = None) -> int:
    """Print the error the way every command does (on stderr); return its exit code."""
    print(f"refplan {command}: {error}", file=stream or sys.stderr)
    return error.exit_code


def add_domain_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--domain",
        type=Path,
        default=None,
        help="domain.pddl of the running system (default: domains/<kb's domain>/domain.pddl "
        "in the repository)",
    )


def domain_file(name: str | None, given: Path | None) -> Path:
    """`given`, or the repository's file of the kb's domain `name`."""
    if given is not None:
        return given
    if name is None or not _DOMAIN_NAME.fullmatch(name):
        raise CommandError(f"the kb's domain name {name!r} is not a folder name: give --domain")
    return DOMAINS / name / "domain.pddl"


def load_world_domain(name: str | None, given: Path | None) -> Domain:
    """The domain the kb's world (of domain `name`, None: not known) is in, from `given`
    or the repository; CommandError (EXIT_USAGE) if it cannot be read or is another."""
    from services.pddl import PddlError, load_domain  # only the commands that need it

    path = domain_file(name, given)
    try:
        domain = load_domain(path)
    except OSError as error:
        raise CommandError(
            f"cannot read the domain of {name!r} at {path}: {error.strerror} (give --domain)",
            EXIT_USAGE,
        ) from None
    except PddlError as error:
        raise CommandError(str(error), EXIT_USAGE) from None
    if name is not None and domain.name != name:
        raise CommandError(
            f"{path} defines domain {domain.name!r}, the kb's world is in {name!r}", EXIT_USAGE
        )
    return domain
