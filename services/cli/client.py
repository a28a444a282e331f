"""What every bus-client command shares: the router to connect to, a finite connect
timeout, typed requests, and exit codes.

Rules
    - The stack is the one this checkout started: its supervisor writes `StackInfo`
      (router, namespace, where the CLI's credentials are) to `recordings/.stack.json`,
      and a command reads it. None running: a one-line error and exit 1; a command never
      falls back to whatever listens on a well-known port.
    - Explicit choices win, in this order: `--port N` (the stack of this user that holds
      N, with its credentials; a router without authentication otherwise),
      $REFPLAN_STACK_INFO (another run-info file), $REFPLAN_ROUTER (with the credentials
      in $REFPLAN_CREDENTIALS, if set). `--namespace` overrides the stack's namespace.
    - `--port`, `--namespace` and `--timeout` are checked before anything is sent (exit 2).
      A command never waits forever for the router: the error names it.
    - Exit codes: 0 done, 1 the system is not reachable or did not do it, 2 bad arguments
      (including a request the service refused as invalid).
    - A command's error goes to stderr as `refplan <command>: <what went wrong, where>`.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import msgspec
import zenoh

from schemas.base import DEFAULT_NAMESPACE, Topic
from schemas.errors import ErrorCode
from services.cli.exits import EXIT_FAILED, EXIT_USAGE
from services.runtime import credentials, stackinfo
from services.runtime.bus import Bus, RequestError
from services.runtime.config import (
    NAMESPACE_ENV,
    ROUTER_ENV,
    ConfigError,
    check_namespace,
    check_port,
    endpoint,
    zenoh_config_json,
)
from services.runtime.credentials import Credentials
from services.runtime.stackinfo import STACK_INFO_ENV, StackInfo
from services.runtime.zenoh_bus import ZenohBus

if TYPE_CHECKING:
    from services.pddl import Domain


REPO = Path(__file__).resolve().parents[2]
DOMAINS = REPO / "domains"
CHECKOUT_STACK_INFO = stackinfo.checkout_info_path(REPO / "recordings")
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
        help="router port on 127.0.0.1 (default: the stack this checkout started, "
        f"found in recordings/{stackinfo.STACK_INFO_NAME})",
    )
    parser.add_argument(
        "--namespace", default=None, help="key prefix (default: the stack's namespace)"
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=timeout_s,
        metavar="S",
        help="seconds to wait for the router and for each service's answer (default: %(default)s)",
    )


class Target(msgspec.Struct, frozen=True, kw_only=True):
    """The router a command talks to, as whom, and in which namespace."""

    router: str
    namespace: str
    login: Credentials | None = None
    run_id: str = ""


def find_stack(args: argparse.Namespace) -> Target:
    """Where the command's stack is (see the module's rules); CommandError if none."""
    try:
        if args.port is not None:
            check_port(args.port)
        if args.namespace is not None:
            check_namespace(args.namespace)
        if not (math.isfinite(args.timeout) and args.timeout > 0):
            raise ConfigError(f"--timeout must be a positive number of seconds, got {args.timeout}")
        if args.port is not None:
            claim = stackinfo.claim_of(args.port)
            if claim is not None:
                return _target_of(claim, args.namespace)
            return Target(router=endpoint(args.port), namespace=args.namespace or DEFAULT_NAMESPACE)
        if info_file := os.environ.get(STACK_INFO_ENV):
            return _target_of(_running(Path(info_file)), args.namespace)
        if router := os.environ.get(ROUTER_ENV):
            return Target(
                router=router,
                namespace=args.namespace or os.environ.get(NAMESPACE_ENV, DEFAULT_NAMESPACE),
                login=credentials.from_environment(),
            )
        return _target_of(_running(CHECKOUT_STACK_INFO), args.namespace)
    except ConfigError as error:
        raise CommandError(str(error), EXIT_USAGE) from None


def _running(info_file: Path) -> StackInfo:
    info = stackinfo.read(info_file)
    if info is None:
        raise CommandError(
            f"no stack started by this checkout is running ({info_file} names none alive): "
            "start one with `refplan up` (or give --port)"
        )
    return info


def _target_of(info: StackInfo, namespace: str | None) -> Target:
    try:
        login = credentials.load(Path(info.cli_credentials))
    except ConfigError as error:
        raise CommandError(f"the stack of run {info.run_id}: {error}") from None
    return Target(
        router=info.router, namespace=namespace or info.namespace, login=login, run_id=info.run_id
    )


def connect(args: argparse.Namespace, command: str) -> ZenohBus:
    """A client session to the command's stack (`find_stack`), logged in as the CLI;
    CommandError if its router does not let us in within `--timeout`."""
    target = find_stack(args)
    config = zenoh_config_json(
        mode="client",
        connect=[target.router],
        connect_timeout_ms=max(1, int(args.timeout * 1000)),
        auth=target.login.zenoh_auth() if target.login else None,
    )
    try:
        bus = ZenohBus(config, namespace=target.namespace, service=f"cli-{command}")
    except zenoh.ZError:
        run = f"run {target.run_id}, " if target.run_id else ""
        raise CommandError(
            f"no router on {target.router}: is `refplan up` running? "
            f"({run}none let us in within {args.timeout:g} s)"
        ) from None
    bus.router = target.router  # type: ignore[attr-defined]
    return bus


def request(bus: Bus, topic: Topic[Any, Any], message: Any, service: str, timeout_s: float) -> Any:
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
