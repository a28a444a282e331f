"""Starts, watches, restarts and stops the services of a stack.

Rules:
- Services start in dependency order; each one is started only after everything it
  depends on is ready, i.e. its liveliness token `health/<name>` is alive.
- Each child runs in its own process group (a terminal's Ctrl-C reaches only the
  supervisor, which then stops everything in order) and dies with the supervisor
  (the service lifecycle sets the parent-death signal).
- A child that exits while the stack runs is restarted after a backoff that doubles
  from `BACKOFF_INITIAL_S` up to `BACKOFF_MAX_S`, and resets once the child has been ready
  for `BACKOFF_RESET_S`. After `MAX_FAILED_STARTS` exits in a row without ever getting
  ready, it is given up (FAILED).
- Stopping goes in reverse start order: SIGTERM to the child's group, SIGKILL after the
  stack's grace period.
The wall clock is used here only to manage processes; no decision of the system uses it.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from schemas.health import HEALTH
from schemas.supervisor import ServiceState, ServiceStatus, SupervisorStatus
from services.runtime.bus import Bus
from services.runtime.lifecycle import SUPERVISOR_PID_ENV
from services.supervisor.stack import ServiceSpec, Stack, start_order

BACKOFF_INITIAL_S = 0.25
BACKOFF_MAX_S = 8.0
BACKOFF_RESET_S = 10.0
MAX_FAILED_STARTS = 5
POLL_S = 0.05

log = logging.getLogger("refplan.supervisor")


class StartupError(RuntimeError):
    """A service did not get ready: the message names it and says how it failed."""


@dataclass
class Child:
    spec: ServiceSpec
    command: list[str]
    process: subprocess.Popen[bytes] | None = None
    state: ServiceState = ServiceState.STOPPED
    alive: bool = False  # its liveliness token is present
    restarts: int = 0
    failed_starts: int = 0
    last_exit_code: int | None = None
    ready_since: float | None = None
    restart_at: float | None = None
    backoff_s: float = BACKOFF_INITIAL_S

    def status(self) -> ServiceStatus:
        pid = self.process.pid if self.process and self.process.poll() is None else 0
        return ServiceStatus(
            name=self.spec.name,
            state=self.state,
            pid=pid,
            restarts=self.restarts,
            last_exit_code=self.last_exit_code,
        )


class Supervisor:
    def __init__(
        self,
        stack: Stack,
        bus: Bus,
        *,
        commands: dict[str, list[str]],
        env: dict[str, str],
        run_id: str,
        child_env: dict[str, dict[str, str]] | None = None,
        on_change: Callable[[str], None] = lambda line: None,
    ) -> None:
        self.stack = stack
        self.bus = bus
        self.run_id = run_id
        self._env = {**os.environ, **env, SUPERVISOR_PID_ENV: str(os.getpid())}
        self._child_env = child_env or {}
        self._order = start_order(stack)
        self.children = {s.name: Child(spec=s, command=commands[s.name]) for s in self._order}
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self._say = on_change
        self.bus.watch_tokens(self.bus.key(HEALTH, "*"), self._on_token)

    # -- liveliness (called on the bus dispatcher) -----------------------------------------
    def _on_token(self, key: str, alive: bool) -> None:
        name = key.rsplit("/", 1)[-1]
        with self._changed:
            child = self.children.get(name)
            if child is None:
                return
            child.alive = alive
            self._changed.notify_all()

    # -- process management (called on the supervisor's own thread) -----------------------
    def _spawn(self, child: Child) -> None:
        # The stack file's own env has the last word (a test may point one service elsewhere).
        env = {**self._env, **self._child_env.get(child.spec.name, {}), **child.spec.env}
        child.process = subprocess.Popen(child.command, env=env, start_new_session=True)
        child.state = ServiceState.STARTING
        child.ready_since = None
        child.restart_at = None
        log.info("started %s (pid %d)", child.spec.name, child.process.pid)

    def start(self) -> None:
        """Start every service in order, each gated on its readiness. Raises StartupError."""
        for spec in self._order:
            child = self.children[spec.name]
            started = time.monotonic()
            self._spawn(child)
            self._await_ready(child)
            self._say(
                f"{spec.name} ready (pid {child.process.pid}, "  # type: ignore[union-attr]
                f"{time.monotonic() - started:.1f} s)"
            )

    def _await_ready(self, child: Child) -> None:
        deadline = time.monotonic() + child.spec.ready_timeout_s
        with self._changed:
            while not child.alive:
                code = child.process.poll() if child.process else None
                if code is not None:
                    raise StartupError(
                        f"service {child.spec.name!r} exited with code {code} "
                        f"before it was ready (command: {' '.join(child.command)})"
                    )
                if time.monotonic() > deadline:
                    raise StartupError(
                        f"service {child.spec.name!r} was not ready within "
                        f"{child.spec.ready_timeout_s:g} s (ready_timeout_s)"
                    )
                self._changed.wait(POLL_S)
            child.state = ServiceState.READY
            child.ready_since = time.monotonic()

    def watch(self, stop: threading.Event) -> None:
        """Keep the stack running until `stop` is set: restart exits, track health."""
        while not stop.wait(POLL_S):
            now = time.monotonic()
            with self._lock:
                for child in self.children.values():
                    self._tend(child, now)

    def _tend(self, child: Child, now: float) -> None:
        process = child.process
        if child.state in (ServiceState.STOPPED, ServiceState.FAILED):
            return
        if child.state == ServiceState.BACKOFF:
            if child.restart_at is not None and now >= child.restart_at:
                child.restarts += 1
                self._spawn(child)
            return
        if process is None:
            return
        code = process.poll()
        if code is not None:
            self._on_exit(child, code, now)
        elif child.alive and child.state != ServiceState.READY:
            child.state = ServiceState.READY
            child.ready_since = now
            child.failed_starts = 0
            self._say(
                f"{child.spec.name} ready again (pid {process.pid}, restart {child.restarts})"
            )
        elif not child.alive and child.state == ServiceState.READY:
            child.state = ServiceState.UNHEALTHY
            self._say(f"{child.spec.name} lost its liveliness token (pid {process.pid})")
        if child.ready_since is not None and now - child.ready_since > BACKOFF_RESET_S:
            child.backoff_s = BACKOFF_INITIAL_S

    def _on_exit(self, child: Child, code: int, now: float) -> None:
        child.last_exit_code = code
        was_ready = child.state in (ServiceState.READY, ServiceState.UNHEALTHY)
        child.failed_starts = 0 if was_ready else child.failed_starts + 1
        if not child.spec.restart or child.failed_starts >= MAX_FAILED_STARTS:
            child.state = ServiceState.FAILED
            self._say(f"{child.spec.name} exited with code {code}; not restarting")
            return
        child.state = ServiceState.BACKOFF
        child.restart_at = now + child.backoff_s
        self._say(f"{child.spec.name} exited with code {code}; restarting in {child.backoff_s:g} s")
        child.backoff_s = min(child.backoff_s * 2, BACKOFF_MAX_S)

    def stop(self) -> None:
        """Stop every child in reverse start order: SIGTERM, and wait for it to exit before
        the next; whatever still runs when the stack's grace period (for the whole stop)
        is over gets SIGKILL. So stopping is ordered and bounded however many hang."""
        deadline = time.monotonic() + self.stack.stop_grace_s
        for spec in reversed(self._order):
            with self._lock:
                child = self.children[spec.name]
                child.state = ServiceState.STOPPED
                process = child.process
            if process is None or process.poll() is not None:
                continue
            started = time.monotonic()
            _signal_group(process, signal.SIGTERM)
            try:
                process.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self._say(
                    f"{spec.name} still runs after the {self.stack.stop_grace_s:g} s "
                    "grace period; killing it"
                )
                _signal_group(process, signal.SIGKILL)
                process.wait()
            self._say(
                f"{spec.name} stopped (exit code {process.returncode}, "
                f"{time.monotonic() - started:.1f} s)"
            )

    def status(self) -> SupervisorStatus:
        with self._lock:
            services = tuple(self.children[s.name].status() for s in self._order)
        return SupervisorStatus(
            stack=self.stack.name, run_id=self.run_id, pid=os.getpid(), services=services
        )


def _signal_group(process: subprocess.Popen[bytes], signum: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signum)
