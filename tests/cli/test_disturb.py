"""`refplan disturb` as a process against real services (kb and the symbolic robot): a
move reaches the kb now or at a sim time; misspelt names get the closest known ones; what
the symbolic robot cannot do is refused with its reason; bad arguments fail before any
connection; no system is exit 1."""

from __future__ import annotations

import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.clock import CLOCK, Clock
from schemas.world import KB_DELTA, WorldDelta
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.processes import FAST_SKILLS, Services
from tests.support.net import client_bus, free_port
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

CUP_POSITION = ("state", "--predicate", "position", "--arg", "cup1")


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    services = Services(router, tmp_path)
    try:
        services.start("kb")
        services.start("skills", *FAST_SKILLS)
        yield services
    finally:
        services.stop()


def refplan(*argv: str) -> subprocess.CompletedProcess[str]:
    """`refplan <argv>` as a process, with no router to talk to."""
    command = [sys.executable, "-m", "services.cli.main", *argv]
    return subprocess.run(command, capture_output=True, text=True, timeout=30)


def cup_is_on(services: Services, base: str) -> bool:
    return f"(= (position cup1) {base})" in services.cli(*CUP_POSITION).stdout


def test_a_move_now_reaches_the_kb(services: Services) -> None:
    done = services.cli("disturb", "move", "cup1", "shelf-right", "--id", "d1")
    assert done.returncode == 0, done.stderr
    assert done.stdout == "d1 accepted: move cup1 to shelf-right, now\n"
    wait_for(lambda: cup_is_on(services, "shelf-right"), 10, "cup1 on shelf-right in the kb")


def test_a_move_at_a_sim_time_waits_for_it(services: Services, router: ZenohBus) -> None:
    deltas: list[WorldDelta] = []
    latest: list[Clock] = []
    ticked = threading.Event()

    def on_tick(tick: Clock, _key: str) -> None:
        latest[:] = [tick]
        ticked.set()

    with client_bus(router.endpoint) as bus:  # type: ignore[attr-defined]
        bus.subscribe(KB_DELTA, lambda delta, _key: deltas.append(delta))
        bus.subscribe(CLOCK, on_tick)
        assert ticked.wait(10), "no clock"
        # 10 s of sim time ahead: 200 steps of 50 ms, 4 s of wall time at 20 ms a step.
        at_s = latest[0].stamp_ns / 1e9 + 10.0
        done = services.cli("disturb", "move", "cup1", "shelf-right", "--at-s", f"{at_s:.3f}")
        assert done.returncode == 0, done.stderr
        assert f"at {float(f'{at_s:.3f}'):g} s (step " in done.stdout
        wait_for(lambda: bool(deltas), 20, "the disturbance's delta")
    (delta,) = deltas
    assert delta.source.startswith("disturbance cli-")
    assert delta.stamp_ns >= round(float(f"{at_s:.3f}") * 1e9)  # not before its time


def test_a_past_sim_time_is_refused_naming_the_clock(services: Services) -> None:
    done = services.cli("disturb", "remove", "cup1", "--at-s", "0")
    assert done.returncode == 2
    assert "--at-s 0: sim time is already" in done.stderr and "give a later time" in done.stderr
    assert cup_is_on(services, "shelf-left")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["move", "cpu1", "shelf-right"], "unknown object 'cpu1' (did you mean cup1?"),
        (["move", "cup1", "shelf-rigth"], "unknown furniture 'shelf-rigth' (did you mean shelf-right or shelf-left?"),
        (["move", "cup1", "omnirob"], "unknown furniture 'omnirob'"),
        (["move", "pantry", "shelf-right"], "unknown object 'pantry'"),
        (["move", "cup1", "shelf-right", "--on", "grsp"], "--on: unknown action 'grsp' (did you mean grasp?"),
    ],
)  # fmt: skip
def test_misspelt_names_get_the_closest_known_ones(
    services: Services, argv: list[str], message: str
) -> None:
    done = services.cli("disturb", *argv)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith(f"refplan disturb: {message}"), done.stderr
    assert len(done.stderr.splitlines()) == 1


def test_what_the_symbolic_robot_cannot_do_is_refused_with_its_reason(services: Services) -> None:
    for argv in (["remove", "cup1"], ["move", "cup1", "--pose", "1,2,0.8"]):
        done = services.cli("disturb", *argv)
        assert done.returncode == 2, done.stderr
        assert "robot refused (invalid)" in done.stderr, done.stderr
        assert "the symbolic world can only move an object to a named place" in done.stderr
    assert cup_is_on(services, "shelf-left")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["remove", "cup1", "shelf-right"], "remove takes no destination"),
        (["move", "cup1"], "move: say where to: a furniture or --pose X,Y,Z"),
        (["add", "cup1", "shelf-left", "--pose", "1,2,3"], "add: give a furniture or --pose, not both"),
        (["move", "cup1", "--pose", "1,2"], "--pose '1,2': expected X,Y,Z in metres"),
        (["move", "cup1", "--pose", "1,nan,2"], "--pose '1,nan,2': coordinates must be finite"),
        (["move", "cup1", "dining-table", "--on", "grasp:begun"], "--on 'grasp:begun': unknown skill status 'begun'"),
        (["remove", "cup1", "--at-s", "-1"], "--at-s must be a sim time in seconds >= 0, got -1.0"),
    ],
)  # fmt: skip
def test_bad_arguments_fail_before_connecting(argv: list[str], message: str) -> None:
    done = refplan("disturb", *argv, "--port", str(free_port()))  # nothing listens there
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith(f"refplan disturb: {message}"), done.stderr


def test_no_system_is_exit_1() -> None:
    done = refplan("disturb", "remove", "cup1", "--port", str(free_port()), "--timeout", "0.5")
    assert done.returncode == 1
    assert "no router on tcp/127.0.0.1:" in done.stderr
