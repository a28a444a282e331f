"""A stack run by `refplan up` in a child process, seen from outside as a user sees it:
found through its run-info file, talked to with the command line's credentials.

For benchmarks and fault campaigns: start it, wait until every service is ready, read
the supervisor's status, kill or pause a service, stop the stack, and list any process of
the run that outlived it. Waiting is on conditions with deadlines, polled; the wall clock
is used here only to bound waits and to measure.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, TypeVar

from schemas.supervisor import (
    SUPERVISOR_STATUS,
    ServiceState,
    ServiceStatus,
    StatusQuery,
    SupervisorStatus,
)
from services.bench.errors import BenchError
from services.runtime import credentials, stackinfo
from services.runtime.bus import RequestError
from services.runtime.config import ROUTER_ENV, endpoint, zenoh_config_json
from services.runtime.stackinfo import STACK_INFO_ENV, StackInfo
from services.runtime.zenoh_bus import ZenohBus
from services.supervisor.ports import free_port

T = TypeVar("T")
POLL_S = 0.02


def wait_until(condition: Callable[[], T | None], timeout_s: float, what: str) -> T:
    """Poll `condition` until it gives a truthy value; BenchError naming `what` after the
    deadline."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise BenchError(f"timed out after {timeout_s:g} s waiting for {what}")
        time.sleep(POLL_S)


class RunningStack:
    """`refplan up --stack STACK --recordings DIR --port <free>`; use as a context manager
    (leaving it kills whatever is left). DIR is `recordings`, by default
    `<folder>/recordings`."""

    def __init__(
        self, stack_file: Path, folder: Path, log: IO[str], recordings: Path | None = None
    ) -> None:
        self.recordings = recordings or folder / "recordings"
        self.recordings.mkdir(parents=True, exist_ok=True)
        self.info_file = stackinfo.checkout_info_path(self.recordings)
        self.port = free_port()
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "services.cli.main",
                "up",
                "--stack",
                str(stack_file),
                "--port",
                str(self.port),
                "--recordings",
                str(self.recordings),
            ],
            env={**os.environ, STACK_INFO_ENV: str(self.info_file)},
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        self._bus: ZenohBus | None = None

    def __enter__(self) -> RunningStack:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- talking to it -------------------------------------------------------------------

    def info(self, timeout_s: float = 60.0) -> StackInfo:
        def live() -> StackInfo | None:
            if self.process.poll() is not None:
                raise BenchError(f"refplan up exited with {self.process.returncode}")
            return stackinfo.read(self.info_file)

        return wait_until(live, timeout_s, f"the run-info file {self.info_file}")

    def bus(self) -> ZenohBus:
        """A client session logged in as the command line (made once)."""
        if self._bus is None:
            self._bus = self.session_as(credentials.CLI_USER, "bench")
        return self._bus

    def session_as(self, user: str, service: str) -> ZenohBus:
        """A new client session logged in as `user` of this run (the CLI, or a service a
        test poses as); the caller closes it."""
        info = self.info()
        login_file = (
            Path(info.cli_credentials)
            if user == credentials.CLI_USER
            else credentials.credentials_file(Path(info.run_dir), user)
        )
        config = zenoh_config_json(
            mode="client",
            connect=[info.router],
            connect_timeout_ms=5000,
            auth=credentials.load(login_file).zenoh_auth(),
        )
        return ZenohBus(config, namespace=info.namespace, service=service)

    def status(self) -> SupervisorStatus | None:
        try:
            return self.bus().request(SUPERVISOR_STATUS, StatusQuery(), timeout_s=2.0)
        except RequestError:
            return None

    def services(self) -> dict[str, ServiceStatus]:
        status = self.status()
        return {s.name: s for s in status.services} if status else {}

    def wait_ready(self, count: int, timeout_s: float = 90.0) -> dict[str, ServiceStatus]:
        def ready() -> dict[str, ServiceStatus] | None:
            services = self.services()
            all_ready = len(services) == count and all(
                s.state is ServiceState.READY for s in services.values()
            )
            return services if all_ready else None

        return wait_until(ready, timeout_s, f"{count} services ready")

    # --- faults --------------------------------------------------------------------------

    def signal(self, service: str, number: signal.Signals) -> ServiceStatus:
        status = self.services().get(service)
        if status is None or not status.pid:
            raise BenchError(f"no running service {service!r} to signal")
        os.kill(status.pid, number)
        return status

    def wait_restarted(self, service: str, restarts: int, timeout_s: float = 30.0) -> float:
        """Seconds until `service` is ready again after its `restarts`-th restart."""
        started = time.monotonic()

        def again() -> bool:
            status = self.services().get(service)
            return bool(
                status and status.restarts >= restarts and status.state is ServiceState.READY
            )

        wait_until(again, timeout_s, f"{service} ready again")
        return time.monotonic() - started

    # --- ending --------------------------------------------------------------------------

    def stop(self, timeout_s: float = 30.0) -> int:
        """SIGTERM to the supervisor, as Ctrl-C; its exit code."""
        self._close_bus()
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            return self.process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            raise BenchError(f"refplan up did not stop within {timeout_s:g} s") from None

    def survivors(self) -> list[str]:
        """Processes of this run still alive (found by the router endpoint they were given,
        Fast Downward's included): `name[pid]`."""
        return [f"{name}[{pid}]" for pid, name in self._processes()]

    def close(self) -> None:
        self._close_bus()
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        for pid, _name in self._processes():
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)

    def _processes(self) -> list[tuple[int, str]]:
        """(pid, name) of every process whose environment names this run's router."""
        marker = f"{ROUTER_ENV}={self.router_endpoint()}".encode()
        found = []
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit() or int(entry.name) == os.getpid():
                continue
            try:
                if marker in (entry / "environ").read_bytes().split(b"\0"):
                    found.append((int(entry.name), (entry / "comm").read_text().strip()))
            except OSError:
                continue
        return found

    def router_endpoint(self) -> str:
        return endpoint(self.port)

    def _close_bus(self) -> None:
        if self._bus is not None:
            self._bus.close()
            self._bus = None
