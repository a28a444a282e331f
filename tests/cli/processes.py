"""Real service processes for CLI tests: started on the test router, waited for by their
liveliness tokens, stopped (SIGTERM, then SIGKILL) at the end; logs kept in tmp_path."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from services.runtime.config import ROUTER_ENV
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.conftest import DOMAIN, PROBLEM, REPO
from tests.support.waiting import wait_for

WORLD = ["--domain", str(DOMAIN), "--problem", str(PROBLEM)]
# A symbolic robot that takes 2 steps of 20 ms per skill: a five-step plan runs in ~0.2 s.
FAST_SKILLS = ["--duration", "*=2", "--step-period-s", "0.02"]


class Services:
    def __init__(self, router: ZenohBus, logs: Path, world: list[str] | None = None) -> None:
        self.router = router
        self.world = WORLD if world is None else world
        self.logs = logs
        self.env = {**os.environ, ROUTER_ENV: router.endpoint}  # type: ignore[attr-defined]
        self.processes: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, name: str, *extra: str) -> subprocess.Popen[bytes]:
        """`python -m services.<name>` on the world (default: the household fetch-cup);
        waits until ready."""
        log = (self.logs / f"{name}.log").open("wb")
        process = subprocess.Popen(
            [sys.executable, "-m", f"services.{name}", *self.world, *extra],
            env=self.env,
            cwd=REPO,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        log.close()
        self.processes[name] = process
        wait_for(
            lambda: (
                process.poll() is not None
                or self.router.alive_tokens(f"refplan/default/health/{name}")
            ),
            30,
            f"{name} to be ready",
        )
        assert process.poll() is None, f"{name} exited: {self.log(name)}"
        return process

    def log(self, name: str) -> str:
        return (self.logs / f"{name}.log").read_text()

    def cli(self, *argv: str, timeout_s: float = 60) -> subprocess.CompletedProcess[str]:
        """`refplan <argv>` as a process, on the test router."""
        return subprocess.run(
            [sys.executable, "-m", "services.cli.main", *argv],
            env=self.env,
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )

    def cli_background(self, *argv: str) -> subprocess.Popen[str]:
        return subprocess.Popen(
            [sys.executable, "-m", "services.cli.main", *argv],
            env=self.env,
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    def stop(self) -> None:
        for process in reversed(self.processes.values()):
            if process.poll() is None:
                process.terminate()
        for process in self.processes.values():
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
