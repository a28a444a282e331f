"""`refplan up`: host the Zenoh router, run a stack under the supervisor, stop cleanly."""

from __future__ import annotations

import datetime
import logging
import signal
import sys
import threading
from pathlib import Path

from schemas.supervisor import SUPERVISOR_STATUS
from services.runtime.config import NAMESPACE_ENV, ROUTER_ENV, endpoint, zenoh_config_json
from services.runtime.zenoh_bus import ZenohBus
from services.supervisor.stack import Stack, expand, load_stack
from services.supervisor.supervisor import StartupError, Supervisor

REPO_ROOT = Path(__file__).resolve().parents[2]
RUN_ID_ENV = "REFPLAN_RUN_ID"
ROUTER_CLOSE_GRACE_S = 3.0  # then SIGALRM's default action ends the process

log = logging.getLogger("refplan.up")


def new_run_id(stack: str) -> str:
    """`<UTC time>_<stack>`: names the run and its recording (wall time names, never decides)."""
    now = datetime.datetime.now(datetime.UTC)
    return f"{now:%Y%m%dT%H%M%SZ}_{stack}"


def commands_of(stack: Stack, values: dict[str, str]) -> dict[str, list[str]]:
    return {s.name: expand(s.command, values) for s in stack.services}


def run_up(
    stack_path: Path,
    *,
    port: int,
    namespace: str,
    recordings: Path,
    say=lambda line: print(f"[refplan up] {line}", file=sys.stderr, flush=True),
) -> int:
    """Run the stack until SIGINT/SIGTERM. Returns 0 after a clean stop, 1 if start-up failed."""
    stack = load_stack(stack_path)
    run_id = new_run_id(stack.name)
    recordings.mkdir(parents=True, exist_ok=True)
    values = {
        "python": sys.executable,
        "root": str(REPO_ROOT),
        "recordings": str(recordings),
        "stack": stack.name,
        "stack_file": str(stack_path.resolve()),  # the recorder keeps it with the run
        "run_id": run_id,
    }
    commands = commands_of(stack, values)
    router = endpoint(port)
    stop = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        say(f"{signal.Signals(signum).name}: stopping")
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    with ZenohBus(
        zenoh_config_json(mode="router", listen=[router]), namespace=namespace, service="supervisor"
    ) as bus:
        env = {ROUTER_ENV: router, NAMESPACE_ENV: namespace, RUN_ID_ENV: run_id}
        supervisor = Supervisor(
            stack, bus, commands=commands, env=env, run_id=run_id, on_change=say
        )
        bus.serve(SUPERVISOR_STATUS, lambda _query, _key: supervisor.status())
        say(f"run {run_id}: router on {router}, namespace {namespace!r}, stack {stack_path}")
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
            # Closing the router must not keep a stopped stack's supervisor alive.
            signal.setitimer(signal.ITIMER_REAL, ROUTER_CLOSE_GRACE_S)
        say("stopped")
        return code
