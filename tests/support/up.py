"""`refplan up` of a stack in a subprocess, on a free port, with `refplan status` queries."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import psutil

from services.runtime.config import ROUTER_ENV
from tests.support.net import free_port


class Up:
    def __init__(self, tmp_path: Path, stack: Path, services: int) -> None:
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
            stdout=self.log,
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

    def output(self) -> str:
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
