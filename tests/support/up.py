"""`refplan up` of a stack in a subprocess, on a free port, with `refplan status` queries.

The CLI finds the stack as a user's would: through the run-info file its supervisor
writes (`<recordings>/.stack.json`, named by $REFPLAN_STACK_INFO since tests record to
their own folder); bus clients log in with the run's credentials (`client`)."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import IO, Any

import psutil

from services.runtime import stackinfo
from services.runtime.config import ROUTER_ENV, endpoint
from services.runtime.stackinfo import STACK_INFO_ENV, StackInfo
from services.runtime.zenoh_bus import ZenohBus
from tests.support.net import client_bus, free_port


class Up:
    def __init__(
        self,
        tmp_path: Path,
        stack: Path,
        services: int,
        output: IO[Any] | int | None = None,
        port: int | None = 0,
    ) -> None:
        """`output`: where the supervisor writes (default: `tmp_path/up.log`, see `output()`).
        `port`: 0 for a free one given as `--port`; None to give no `--port` (the
        supervisor chooses; `port` is then read from the run-info file)."""
        self._port = free_port() if port == 0 else port
        self.expected_services = services
        tmp_path.mkdir(parents=True, exist_ok=True)
        self.recordings = tmp_path / "recordings"
        self.stack_info = stackinfo.checkout_info_path(self.recordings)
        self.env = {**os.environ, STACK_INFO_ENV: str(self.stack_info)}
        self.log = (tmp_path / "up.log").open("w+")
        port_argument = [] if self._port is None else ["--port", str(self._port)]
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "services.cli.main",
                "up",
                "--stack",
                str(stack),
                *port_argument,
                "--recordings",
                str(self.recordings),
            ],
            stdout=self.log if output is None else output,
            stderr=subprocess.STDOUT,
        )

    @property
    def port(self) -> int:
        if self._port is None:
            info = stackinfo.read(self.stack_info)
            assert info is not None, f"no live {self.stack_info}:\n{self.output()}"
            self._port = info.port
        return self._port

    def cli(self, *argv: str, timeout_s: float = 60) -> subprocess.CompletedProcess[str]:
        """`refplan <argv>` as a process that finds this stack by its run-info file."""
        return subprocess.run(
            [sys.executable, "-m", "services.cli.main", *argv],
            env=self.env,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )

    def status(self) -> dict[str, Any] | None:
        result = self.cli("status", "--json", "--timeout", "2", timeout_s=30)
        return json.loads(result.stdout) if result.returncode == 0 else None

    def services(self) -> dict[str, dict[str, Any]]:
        status = self.status()
        return {s["name"]: s for s in status["services"]} if status else {}

    def all_ready(self) -> bool:
        services = self.services()
        return len(services) == self.expected_services and all(
            s["state"] == "ready" for s in services.values()
        )

    def info(self) -> StackInfo:
        """Where the running stack is (its port claim: run id, run folder, credentials)."""
        info = stackinfo.claim_of(self.port)
        assert info is not None, f"no live stack claims port {self.port}:\n{self.output()}"
        return info

    def client(self, user: str | None = None, service: str = "test-client") -> ZenohBus:
        """A client of the stack logged in as the CLI, or as `user` (one of its services)."""
        return client_bus(endpoint(self.port), service=service, user=user)

    def output(self) -> str:
        """What the supervisor wrote (its services' stderr included)."""
        self.log.seek(0)
        return self.log.read()

    def children(self) -> list[psutil.Process]:
        """Processes of this run's services, found by the router endpoint they were given."""
        if self._port is None:
            return []
        return [p for p in psutil.process_iter() if _router_of(p).endswith(f":{self._port}")]

    def close(self) -> None:
        """Kill whatever is left (a failed test must not leave processes behind)."""
        if self._port is None and self.process.poll() is None:
            with contextlib.suppress(AssertionError):
                _ = self.port  # to find the children by their router once it is dead
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        for child in self.children():
            with contextlib.suppress(psutil.NoSuchProcess):  # it may end meanwhile
                child.kill()
        self.log.close()


def _router_of(process: psutil.Process) -> str:
    try:
        return process.environ().get(ROUTER_ENV, "")
    except psutil.Error:
        return ""
