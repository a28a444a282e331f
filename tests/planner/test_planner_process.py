"""The planner as a real process, mid-search on a long task: whatever ends it (SIGTERM,
SIGKILL, SIGKILL of its supervisor) ends Fast Downward too, within a bound; while it
searches, the planner stays ready (its liveliness token holds)."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

from schemas.plans import PLANNER_PLAN, PlanRequest
from services.runtime.bus import Bus, RequestError
from services.runtime.config import endpoint
from services.runtime.zenoh_bus import ZenohBus
from tests.planner import long_search
from tests.support.net import client_bus
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

GONE_WITHIN_S = 10.0
HEALTH = "refplan/default/health/{}"


def service_command(name: str, problem: Path) -> list[str]:
    return [
        sys.executable, "-m", f"services.{name}",
        "--domain", str(long_search.DOMAIN), "--problem", str(problem),
    ]  # fmt: skip


class LongPlan:
    """A plan request for the long task, sent from a thread (it gets no plan: the test
    ends the planner first)."""

    def __init__(self, bus: Bus) -> None:
        self._bus = bus
        self._thread = threading.Thread(target=self._send, daemon=True)
        self._thread.start()

    def _send(self) -> None:
        goal = long_search.goal(long_search.problem())
        request = PlanRequest(domain="household", revision=0, goal=goal, time_limit_s=300)
        with contextlib.suppress(RequestError):  # the planner was ended: no reply
            self._bus.request(PLANNER_PLAN, request, timeout_s=120)


def fast_downward_of(planner_pid: int) -> list[psutil.Process]:
    """The planner's Fast Downward processes once the search runs (translator done)."""

    def found() -> list[psutil.Process]:
        children = psutil.Process(planner_pid).children(recursive=True)
        searching = [p for p in children if p.name() == long_search.SEARCH_BINARY]
        return children if searching else []

    return wait_for(found, 120, "the planner's Fast Downward search")


def assert_gone(processes: list[psutil.Process], what: str) -> None:
    _gone, alive = psutil.wait_procs(processes, timeout=GONE_WITHIN_S)
    left = long_search.alive(alive)
    assert not left, f"{what}: still running after {GONE_WITHIN_S:g} s: {left}"


@pytest.fixture
def stack(
    router: ZenohBus, service_env: dict[str, str], tmp_path: Path
) -> Iterator[tuple[ZenohBus, subprocess.Popen[bytes]]]:
    """A kb and a planner on the long task, both ready."""
    problem = long_search.write_problem(tmp_path)
    started = []
    try:
        for name in ("kb", "planner"):
            started.append(subprocess.Popen(service_command(name, problem), env=service_env))
            wait_for(lambda n=name: router.alive_tokens(HEALTH.format(n)), 60, f"{name} ready")
        yield router, started[1]
    finally:
        for process in started:
            if process.poll() is None:
                process.kill()
            process.wait()


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGKILL], ids=["sigterm", "sigkill"])
def test_ending_the_planner_mid_search_ends_fast_downward(
    stack: tuple[ZenohBus, subprocess.Popen[bytes]], stop: signal.Signals
) -> None:
    router, planner = stack
    with client_bus(router.endpoint) as client:  # type: ignore[attr-defined]
        LongPlan(client)
        fast_downward = fast_downward_of(planner.pid)
        assert router.alive_tokens(HEALTH.format("planner")), "ready while it searches"
        planner.send_signal(stop)
        assert planner.wait(GONE_WITHIN_S) == (0 if stop is signal.SIGTERM else -stop)
        assert_gone(fast_downward, f"Fast Downward after {stop.name} of the planner")


def test_sigkill_of_the_supervisor_mid_search_leaves_no_search(tmp_path: Path) -> None:
    problem = long_search.write_problem(tmp_path)
    stack_file = tmp_path / "planner.toml"
    stack_file.write_text(
        'name = "planner-only"\n'
        + "".join(
            f'[[services]]\nname = "{name}"\ncommand = {_toml_list(service_command(name, problem))}\n'
            + ('after = ["kb"]\n' if name == "planner" else "")
            for name in ("kb", "planner")
        ),
        encoding="utf-8",
    )
    up = Up(tmp_path, stack_file, services=2)
    try:
        wait_for(up.all_ready, 90, "the stack ready")
        planner = up.services()["planner"]["pid"]
        with client_bus(endpoint(up.port)) as client:
            LongPlan(client)
            fast_downward = fast_downward_of(planner)
            services = up.children()
            up.process.kill()
            assert_gone(fast_downward, "Fast Downward after SIGKILL of the supervisor")
            assert_gone(services, "the services after SIGKILL of the supervisor")
    finally:
        up.close()


def _toml_list(words: list[str]) -> str:
    return "[" + ", ".join(f'"{word}"' for word in words) + "]"
