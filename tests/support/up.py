"""`refplan up` of a stack in a subprocess, on a free port, with `refplan status` queries."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import IO, Any

import psutil

from services.runtime import stackinfo
from services.runtime.config import ROUTER_ENV, endpoint
from services.runtime.stackinfo import StackInfo
from services.runtime.zenoh_bus import ZenohBus
from tests.support.net import client_bus, free_port


class Up:
    def __init__(
        self, tmp_path: Path, stack: Path, services: int, output: IO[Any] | int | None = None
    ) -> None:
        """`output`: where the supervisor writes (default: `tmp_path/up.log`, see `output()`)."""
        self.port = free_port()
        self.expected_services = services
        tmp_path.mkdir(parents=True, exist_ok=True)
        self.recordings = tmp_path / "recordings"
        self.log = (tmp_path / "up.log").open("w+")
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "services.cli.main",
                "up",
                "--stack",
                str(stack),
                "--port",
                str(self.port),
                "--recordings",
                str(self.recordings),
            ],
            stdout=self.log if output is None else output,
            stderr=subprocess.STDOUT,
        )

    def status(self) -> dict[str, Any] | None:
        result = subprocess.run(
            [
                sys.executable,
                "-m",
                "services.cli.main",
                "status",
                "--port",
                str(self.port),
                "--json",
                "--timeout",
                "2",
            ],
            capture_output=True,
            text=True,
            timeout=30,
        )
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
        return [p for p in psutil.process_iter() if str(self.port) in _router_of(p)]

    def close(self) -> None:
        """Kill whatever is left (a failed test must not leave processes behind)."""
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        for child in self.children():
            child.kill()
        self.log.close()


def _router_of(process: psutil.Process) -> str:
    try:
        return process.environ().get(ROUTER_ENV, "")
    except psutil.Error:
        return ""
