"""`refplan up`: host the Zenoh router, run a stack under the supervisor, stop cleanly.

A run: choose the port (`ports`), make the run's folder `<recordings>/<run id>/` (0700)
with fresh credentials for each service and the CLI, open the router with Zenoh's
user/password authentication and the stack's access-control rules (`access`), write
where the stack is (`services.runtime.stackinfo`), then start, watch and stop the
services. The run-info file and the port claim are removed when the stack stops.
"""

from __future__ import annotations

import datetime
import logging
import os
import signal
import sys
import threading
from pathlib import Path

import zenoh

from schemas.supervisor import SUPERVISOR_STATUS, StatusQuery, SupervisorStatus
from services.runtime import credentials, stackinfo
from services.runtime.config import (
    NAMESPACE_ENV,
    ROUTER_ENV,
    ConfigError,
    check_namespace,
    endpoint,
    zenoh_config_json,
)
from services.runtime.zenoh_bus import ZenohBus
from services.supervisor.access import access_control
from services.supervisor.console import Console
from services.supervisor.ports import PortTaken, choose_port, free_port
from services.supervisor.stack import Stack, expand, load_stack
from services.supervisor.supervisor import StartupError, Supervisor

REPO_ROOT = Path(__file__).resolve().parents[2]
RUN_ID_ENV = "REFPLAN_RUN_ID"
PORT_ATTEMPTS = 3
ROUTER_CLOSE_GRACE_S = 3.0  # then SIGALRM's default action ends the process

log = logging.getLogger("refplan.up")


def new_run_id(stack: str, recordings: Path) -> str:
    """`<UTC time>_<stack>`: names the run and its recording (wall time names, never
    decides). A name already used in `recordings` or by a live stack of this user (one
    started earlier within the same second) gets `-2`, `-3`, ... after the time. Two
    stacks starting at the same instant may still share a name: ports, pids and run
    folders tell them apart."""
    now = datetime.datetime.now(datetime.UTC)
    taken = stackinfo.live_run_ids()
    for suffix in ("", *(f"-{n}" for n in range(2, 100))):
        run_id = f"{now:%Y%m%dT%H%M%SZ}{suffix}_{stack}"
        if run_id not in taken and not (recordings / run_id).exists():
            return run_id
    raise StackRefused(f"no free run id for stack {stack!r} at {now:%Y%m%dT%H%M%SZ}")


def commands_of(stack: Stack, values: dict[str, str]) -> dict[str, list[str]]:
    return {s.name: expand(s.command, values) for s in stack.services}


class StackRefused(RuntimeError):
    """This stack cannot start here (its port or its checkout's run-info is taken)."""


def run_up(
    stack_path: Path,
    *,
    port: int | None,
    namespace: str,
    recordings: Path,
    console: Console | None = None,
) -> int:
    """Run the stack until SIGINT/SIGTERM. Returns 0 after a clean stop, 1 if start-up
    failed. Raises ConfigError (bad stack, port or namespace) and StackRefused."""
    console = console or Console(sys.stderr)
    say = console.say
    stack = load_stack(stack_path)
    check_namespace(namespace)
    if any(s.name == credentials.CLI_USER for s in stack.services):
        raise ConfigError(f"{stack_path}: a service may not be named {credentials.CLI_USER!r}")
    info_path = stackinfo.checkout_info_path(recordings)
    running = stackinfo.read(info_path)
    if running is not None:
        raise StackRefused(
            f"a stack started from {running.checkout} with recordings in {recordings} "
            f"already runs (run {running.run_id}, port {running.port}, supervisor pid "
            f"{running.supervisor_pid}): stop it, or give another --recordings"
        )
    requested = port
    try:
        port, note = choose_port(requested)
    except PortTaken as error:
        raise StackRefused(str(error)) from None
    if note:
        say(note)
    run_id = new_run_id(stack.name, recordings)
    run_dir = recordings / run_id
    run_dir.mkdir(parents=True, exist_ok=True)
    run_dir.chmod(0o700)
    console.open_log(run_dir / "supervisor.log")
    users = [s.name for s in stack.services] + [credentials.CLI_USER]
    logins = credentials.generate(run_dir, users)
    values = {
        "python": sys.executable,
        "root": str(REPO_ROOT),
        "recordings": str(recordings),
        "stack": stack.name,
        "stack_file": str(stack_path.resolve()),  # the recorder keeps it with the run
        "run_id": run_id,
    }
    commands = commands_of(stack, values)
    auth = {"auth": {"usrpwd": {"dictionary_file": str(credentials.dictionary_file(run_dir))}}}
    rules = access_control(namespace, users)
    stop = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        say(f"{signal.Signals(signum).name}: stopping")
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    for attempt in range(PORT_ATTEMPTS):
        router = endpoint(port)
        config = zenoh_config_json(mode="router", listen=[router], auth=auth, access_control=rules)
        try:
            bus = ZenohBus(config, namespace=namespace, service="supervisor")
            break
        except zenoh.ZError as error:
            # Another `refplan up` may have taken the port between our check and our bind;
            # a port we chose ourselves is then chosen again.
            if requested is not None or attempt + 1 == PORT_ATTEMPTS:
                raise StackRefused(f"cannot listen on {router}: {error}") from None
            port = free_port()
            say(f"{router} was taken meanwhile; using port {port}")
    with bus:
        info = stackinfo.StackInfo(
            run_id=run_id,
            stack=stack.name,
            router=router,
            port=port,
            namespace=namespace,
            run_dir=str(run_dir),
            cli_credentials=str(logins[credentials.CLI_USER]),
            supervisor_pid=os.getpid(),
            supervisor_started=stackinfo.process_start_time(os.getpid()),
            checkout=str(REPO_ROOT),
        )
        env = {ROUTER_ENV: router, NAMESPACE_ENV: namespace, RUN_ID_ENV: run_id}
        supervisor = Supervisor(
            stack,
            bus,
            commands=commands,
            env=env,
            child_env={
                name: {credentials.CREDENTIALS_ENV: str(path)} for name, path in logins.items()
            },
            run_id=run_id,
            on_change=say,
        )

        def status(_query: StatusQuery, _key: str) -> SupervisorStatus:
            return supervisor.status()

        bus.serve(SUPERVISOR_STATUS, status)
        claim = stackinfo.claim_path(port)
        for path in (claim, info_path):
            stackinfo.write(path, info)
        say(
            f"run {run_id}: router on {router}, namespace {namespace!r}, stack {stack_path}; "
            f"run folder {run_dir} (credentials in {credentials.credentials_dir(run_dir)})"
        )
        code = 0
        try:
            supervisor.start()
            say(f"all {len(stack.services)} services ready; Ctrl-C to stop")
            supervisor.watch(stop)
        except StartupError as error:
            say(f"error: {error}")
            code = 1
        finally:
            supervisor.stop()
            for path in (info_path, claim):
                stackinfo.remove(path, info)
            # Closing the router must not keep a stopped stack's supervisor alive.
            signal.setitimer(signal.ITIMER_REAL, ROUTER_CLOSE_GRACE_S)
        say("stopped")
    console.close()
    return code
