"""How the CLI finds its stack, and what `refplan up` refuses (issue 7 item 5, issue 8).

Each checkout's supervisor writes `<recordings>/.stack.json`; the CLI reads it (tests
point $REFPLAN_STACK_INFO at their own folder, as a user with `--recordings` would)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from services.runtime.stackinfo import STACK_INFO_ENV
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

REPO = Path(__file__).resolve().parents[2]
FOUNDATION = REPO / "deploy" / "stacks" / "foundation.toml"
ECHO_STACK = """
name = "echo-stack"
[[services]]
name = "alpha"
command = ["{python}", "-m", "tests.support.echo_service", "alpha"]
"""


def refplan(*argv: str, env: dict[str, str] | None = None, timeout_s: float = 60):
    return subprocess.run(
        [sys.executable, "-m", "services.cli.main", *argv],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout_s,
    )


def one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    return lines[0]


def test_two_stacks_of_two_checkouts_run_side_by_side_without_flags(tmp_path: Path) -> None:
    stack = tmp_path / "echo.toml"
    stack.write_text(ECHO_STACK)
    first = Up(tmp_path / "first", stack, services=1, port=None)
    second = Up(tmp_path / "second", stack, services=1, port=None)
    try:
        wait_for(lambda: first.all_ready() and second.all_ready(), 60, "both stacks ready")
        assert first.port != second.port
        supervisors = {up.process.pid for up in (first, second)}
        for up in (first, second):
            status = up.cli("status", "--json", "--timeout", "5")
            assert status.returncode == 0, status.stderr
            assert f'"pid":{up.process.pid},' in status.stdout, "each CLI sees its own stack"
            assert f'"run_id":"{up.info().run_id}"' in status.stdout
        assert len(supervisors) == 2
        # A port another stack holds: refused, naming the port and the owner's run id.
        taken = refplan(
            "up", "--stack", str(stack), "--port", str(first.port),
            "--recordings", str(tmp_path / "third"),
        )  # fmt: skip
        assert taken.returncode == 1
        line = one_line(taken.stderr)
        assert f"port {first.port}" in line and first.info().run_id in line, line
        # The same checkout (same run-info file) cannot start a second stack.
        again = refplan("up", "--stack", str(stack), "--recordings", str(first.recordings))
        assert again.returncode == 1
        assert first.info().run_id in one_line(again.stderr)
    finally:
        for up in (first, second):
            up.process.send_signal(signal.SIGTERM)
            up.process.wait(15)
            up.close()
    assert not first.stack_info.exists(), "the run-info file goes with its stack"


def test_without_a_stack_of_this_checkout_the_cli_says_so(tmp_path: Path) -> None:
    env = {**os.environ, STACK_INFO_ENV: str(tmp_path / ".stack.json")}
    env.pop("REFPLAN_ROUTER", None)
    started = time.monotonic()
    result = refplan("status", env=env)
    assert result.returncode == 1
    assert "no stack started by this checkout is running" in one_line(result.stderr)
    # A stale file (its supervisor gone) is no stack either.
    (tmp_path / ".stack.json").write_text(
        '{"run_id": "old", "stack": "s", "router": "tcp/127.0.0.1:1", "port": 1,'
        ' "namespace": "default", "run_dir": "/nonexistent", "cli_credentials": "/x",'
        ' "supervisor_pid": 1, "supervisor_started": 0, "checkout": "/"}'
    )
    stale = refplan("state", env=env)
    assert stale.returncode == 1 and "no stack" in one_line(stale.stderr)
    assert time.monotonic() - started < 20


@pytest.mark.parametrize(
    "argv",
    [
        ["up", "--port", "99999"],
        ["up", "--port", "0"],
        ["up", "--namespace", ""],
        ["up", "--namespace", "*"],
        ["up", "--namespace", "a/b"],
        ["status", "--port", "99999"],
        ["status", "--namespace", "**"],
        ["status", "--timeout", "-1"],
        ["status", "--timeout", "nan"],
        ["state", "--timeout", "0"],
    ],
)
def test_bad_connection_arguments_are_one_line_errors_with_exit_2(
    tmp_path: Path, argv: list[str]
) -> None:
    env = {**os.environ, STACK_INFO_ENV: str(tmp_path / ".stack.json")}
    if argv[0] == "up":
        argv = [*argv, "--recordings", str(tmp_path)]
    result = refplan(*argv, env=env, timeout_s=30)
    assert result.returncode == 2, result.stdout + result.stderr
    line = one_line(result.stderr)
    assert "Traceback" not in result.stderr and ("port" in line or "namespace" in line or
                                                 "timeout" in line), line  # fmt: skip


def test_a_stopped_kb_is_a_timeout_and_a_resumed_one_answers(tmp_path: Path) -> None:
    """`refplan state --timeout 2` against a SIGSTOPped kb: exit 1, saying it timed out
    (README: 1 = the system is not reachable); after SIGCONT it answers again."""
    up = Up(tmp_path, FOUNDATION, services=2)
    try:
        wait_for(up.all_ready, 60, "recorder and kb ready")
        kb = up.services()["kb"]["pid"]
        os.kill(kb, signal.SIGSTOP)
        try:
            started = time.monotonic()
            result = up.cli("state", "--timeout", "2")
            assert result.returncode == 1, result.stdout + result.stderr
            assert "timed out" in one_line(result.stderr)
            assert time.monotonic() - started < 15
        finally:
            os.kill(kb, signal.SIGCONT)
        again = up.cli("state", "--timeout", "5")
        assert again.returncode == 0, again.stderr
    finally:
        up.close()
