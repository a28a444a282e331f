"""`refplan up` end to end: readiness, status, restart after SIGKILL, clean stops, no orphans."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

from tests.support.net import free_port
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

STACK = """
name = "echo-stack"
[[services]]
name = "alpha"
command = ["{python}", "-m", "tests.support.echo_service", "alpha"]
[[services]]
name = "beta"
command = ["{python}", "-m", "tests.support.echo_service", "beta"]
after = ["alpha"]
"""


@pytest.fixture
def up(tmp_path: Path) -> Iterator[Up]:
    stack = tmp_path / "stack.toml"
    stack.write_text(STACK)
    running = Up(tmp_path, stack, services=2)
    yield running
    running.close()


def alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_up_status_restart_and_clean_stop(up: Up) -> None:
    wait_for(up.all_ready, 30, "both services ready")
    beta = up.services()["beta"]
    assert beta["pid"] > 0 and beta["restarts"] == 0

    os.kill(beta["pid"], signal.SIGKILL)
    wait_for(
        lambda: up.services().get("beta", {}).get("restarts") == 1 and up.all_ready(),
        5,
        "beta restarted and healthy within 5 s",
    )
    assert up.services()["beta"]["last_exit_code"] == -signal.SIGKILL

    pids = [s["pid"] for s in up.services().values()]
    up.process.send_signal(signal.SIGTERM)
    assert up.process.wait(10) == 0
    assert not any(alive(pid) for pid in pids)
    text = up.output()
    assert text.index("beta stopped") < text.index("alpha stopped"), "reverse order"


def test_no_orphans_after_the_supervisor_is_killed(up: Up) -> None:
    wait_for(up.all_ready, 30, "both services ready")
    pids = [s["pid"] for s in up.services().values()]
    up.process.kill()
    up.process.wait()
    assert_all_exit(pids)


# `stuck` looks for its router where there is none: it waits in Zenoh's open for ever,
# as a service restarted just before its supervisor died would.
STUCK_STACK = (
    STACK
    + """
[[services]]
name = "stuck"
command = ["{python}", "-m", "tests.support.echo_service", "stuck"]
after = ["beta"]
env = { REFPLAN_ROUTER = "tcp/127.0.0.1:1" }
"""
)


def test_no_child_outlives_a_killed_supervisor_in_five_runs(tmp_path: Path) -> None:
    stack = tmp_path / "stack.toml"
    stack.write_text(STUCK_STACK)
    for run in range(5):
        up = Up(tmp_path / f"run{run}", stack, services=3)
        try:
            started = wait_for(
                lambda: (s := up.services()).get("stuck", {}).get("pid") and s,  # noqa: B023
                30,
                "alpha and beta ready, stuck started",
            )
            pids = [s["pid"] for s in started.values()]
            up.process.kill()
            up.process.wait()
            assert_all_exit(pids, f"run {run}: ")
        finally:
            up.close()


EXIT_BOUND_S = 10.0


def assert_all_exit(pids: list[int], what: str = "") -> None:
    # A child's session cannot close once the router died with the supervisor, so it ends
    # at its exit deadline: armed by its stop handler, and by its parent watchdog whether
    # or not the handler ran (it once did not, and a child lived on), so at the latest
    # PARENT_POLL_S + EXIT_GRACE_S (3.5 s) after the supervisor died.
    try:
        wait_for(
            lambda: not any(alive(pid) for pid in pids),
            EXIT_BOUND_S,
            "every service to exit after the supervisor's SIGKILL",
        )
    except AssertionError as error:
        raise AssertionError(f"{what}{error}: {describe(pids)}") from None


def describe(pids: list[int]) -> str:
    """Each process's state and signal masks, to tell why it did not exit."""
    parts = []
    for pid in pids:
        try:
            status = Path(f"/proc/{pid}/status").read_text().splitlines()
        except OSError:
            parts.append(f"{pid}: gone")
            continue
        wanted = ("State", "PPid", "SigBlk", "SigIgn", "SigCgt", "SigPnd", "ShdPnd")
        parts.append(
            f"{pid}: " + ", ".join(line for line in status if line.split(":")[0] in wanted)
        )
    return "; ".join(parts)


@pytest.mark.parametrize("output", ["closed pipe", "full disk"])
def test_the_stack_keeps_running_when_the_supervisors_output_fails(
    tmp_path: Path, output: str
) -> None:
    """`refplan up | head -3`, or its log on a full disk: writes fail, the stack runs on."""
    stack = tmp_path / "stack.toml"
    stack.write_text(STACK)
    with open("/dev/full", "w") as full:
        up = Up(
            tmp_path, stack, services=2, output=subprocess.PIPE if output == "closed pipe" else full
        )
    try:
        if output == "closed pipe":
            assert up.process.stdout is not None
            up.process.stdout.readline()  # as `head -1` would, then it exits
            up.process.stdout.close()
        wait_for(up.all_ready, 30, "both services ready")
        os.kill(up.services()["beta"]["pid"], signal.SIGKILL)  # the supervisor will say so
        wait_for(
            lambda: up.services().get("beta", {}).get("restarts") == 1 and up.all_ready(),
            10,
            "beta restarted by a supervisor that cannot write",
        )
        assert up.process.poll() is None
        up.process.send_signal(signal.SIGTERM)
        assert up.process.wait(10) == 0
    finally:
        up.close()


def test_a_service_that_cannot_start_fails_start_up_with_its_name(tmp_path: Path) -> None:
    stack = tmp_path / "bad.toml"
    stack.write_text(
        'name = "bad"\n[[services]]\nname = "broken"\n'
        'command = ["{python}", "-c", "raise SystemExit(3)"]\n'
    )
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "services.cli.main",
            "up",
            "--stack",
            str(stack),
            "--port",
            str(free_port()),
            "--recordings",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 1
    assert "service 'broken' exited with code 3 before it was ready" in result.stderr


def test_status_without_a_running_stack_says_so() -> None:
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "services.cli.main",
            "status",
            "--port",
            str(free_port()),
            "--timeout",
            "0.5",
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 1
    assert "is `refplan up` running?" in result.stderr
