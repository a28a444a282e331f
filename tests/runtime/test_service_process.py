"""A service process under real Zenoh: readiness, garbage floods, clean stop."""

from __future__ import annotations

import ctypes
import platform
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.clock import Clock
from schemas.errors import ErrorCode
from services.runtime.bus import RequestError
from services.runtime.zenoh_bus import ZenohBus
from tests.support.echo_service import ECHO, TICKS
from tests.support.garbage import garbage_payloads
from tests.support.net import client_bus
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

SYS_TGKILL = {"x86_64": 234, "aarch64": 131}.get(platform.machine())


@pytest.fixture
def echo_process(
    router: ZenohBus, service_env: dict[str, str]
) -> Iterator[subprocess.Popen[bytes]]:
    process = subprocess.Popen(
        [sys.executable, "-m", "tests.support.echo_service", "echo"],
        env=service_env,
        stderr=subprocess.PIPE,
    )
    wait_for(lambda: router.alive_tokens("refplan/default/health/echo"), 15, "echo to be ready")
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
        assert process.stderr is not None
        process.stderr.close()


def test_ten_thousand_garbage_payloads_are_logged_answered_and_survived(
    router: ZenohBus, echo_process: subprocess.Popen[bytes]
) -> None:
    with client_bus(router.endpoint) as client:
        ticks, echo = client.key(TICKS, "echo"), client.key(ECHO, "echo")
        payloads = garbage_payloads(10_000, seed=1)
        for payload in payloads[:5_000]:
            client.put_raw(ticks, payload)
        errors = 0
        for payload in payloads[5_000:]:
            answer = client.request_raw(echo, payload, 5.0)
            assert answer is not None, "every request gets a reply"
            ok, reply = answer
            errors += not ok
            assert ok or b'"malformed"' in reply or b'"invalid"' in reply
        assert errors >= 4_900  # a few random payloads may decode as a valid Clock
        client.publish(TICKS, Clock(step=1, dt_ns=1))
        # The echo reply's dt_ns is the number of good ticks the service counted.
        wait_for(
            lambda: client.request(ECHO, Clock(step=3, dt_ns=0), "echo").dt_ns == 1,
            5,
            "the good tick to be counted",
        )
        with pytest.raises(RequestError) as invalid:
            client.request(ECHO, Clock(step=-2, dt_ns=0), "echo")
        assert invalid.value.code == ErrorCode.INVALID
    echo_process.send_signal(signal.SIGTERM)
    assert echo_process.wait(10) == 0
    assert echo_process.stderr is not None
    log = echo_process.stderr.read().decode()
    assert "malformed payload #1 on refplan/default/test/ticks/echo" in log
    assert "malformed payload #1000 on refplan/default/test/echo/echo" in log


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_stop_signal_ends_the_process_cleanly_and_drops_the_token(
    router: ZenohBus, echo_process: subprocess.Popen[bytes], signum: int
) -> None:
    started = time.monotonic()
    echo_process.send_signal(signum)
    assert echo_process.wait(10) == 0
    assert time.monotonic() - started < 5
    wait_for(lambda: not router.alive_tokens("refplan/default/health/echo"), 5, "token gone")


def _tgkill(pid: int, tid: int, signum: int) -> None:
    """Send `signum` to one thread `tid` of process `pid` (what the kernel does when it
    picks that thread for a process-directed signal)."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.syscall(SYS_TGKILL, pid, tid, signum) != 0:
        raise OSError(ctypes.get_errno(), f"tgkill {pid}/{tid}")


@pytest.mark.skipif(SYS_TGKILL is None, reason="tgkill's number is known for x86-64, arm64")
@pytest.mark.parametrize("which", ["first", "last"])
def test_a_stop_signal_stops_the_service_whichever_thread_receives_it(
    router: ZenohBus, echo_process: subprocess.Popen[bytes], which: str
) -> None:
    """The kernel hands a process-directed signal to any thread that does not block it;
    the service must stop whichever it is (Zenoh's, the dispatcher, a later one)."""
    threads = sorted(int(t.name) for t in Path(f"/proc/{echo_process.pid}/task").iterdir())
    others = [tid for tid in threads if tid != echo_process.pid]
    victim = others[0] if which == "first" else others[-1]
    _tgkill(echo_process.pid, victim, signal.SIGTERM)
    try:
        assert echo_process.wait(10) == 0
    except subprocess.TimeoutExpired:
        raise AssertionError(
            f"SIGTERM to thread {victim} of {len(threads)} did not stop the service"
        ) from None
