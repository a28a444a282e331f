"""A recorder killed and restarted within a run loses nothing: the new part gets what
the old one had not put on disk and what was published while no recorder ran (the
publishers' history), and the parts read back as one recording without duplicates."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.clock import CLOCK, Clock
from schemas.recorder import RECORDER_STATUS_QUERY, RecorderStatusQuery
from schemas.world import KB_DELTA, DeltaCause, WorldDelta
from services.cli.main import main as refplan
from services.recorder.recovery import RecordedMessage
from services.recorder.runs import open_run
from services.runtime.zenoh_bus import ZenohBus
from tests.support.net import client_bus
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

CLOCK_KEY = CLOCK.key("default")
DELTA_KEY = KB_DELTA.key("default")


def start_recorder(folder: Path, env: dict[str, str], router: ZenohBus) -> subprocess.Popen[bytes]:
    command = [sys.executable, "-m", "services.recorder", "--dir", str(folder), "--name", "t"]
    # No timed flush within the test: a SIGKILL loses the whole open chunk of the process.
    command += ["--run-id", "r", "--flush-period-s", "600"]
    process = subprocess.Popen(command, env=env, stderr=subprocess.DEVNULL)
    wait_for(lambda: router.alive_tokens("refplan/default/health/recorder"), 15, "recorder ready")
    return process


@pytest.fixture
def processes() -> Iterator[list[subprocess.Popen[bytes]]]:
    started: list[subprocess.Popen[bytes]] = []
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
        process.wait()


def clock_steps(messages: tuple[RecordedMessage, ...]) -> list[int]:
    return [m.log_time_ns for m in messages if m.channel.topic == CLOCK_KEY]


def test_a_killed_recorder_restarts_into_a_part_and_nothing_is_lost(
    tmp_path: Path,
    router: ZenohBus,
    service_env: dict[str, str],
    processes: list[subprocess.Popen[bytes]],
    capsys: pytest.CaptureFixture[str],
) -> None:
    first = start_recorder(tmp_path, service_env, router)
    processes.append(first)
    with client_bus(router.endpoint, service="kb") as sim:  # type: ignore[attr-defined]

        def publish(step: int) -> None:
            sim.publish(CLOCK, Clock(stamp_ns=step, step=step, dt_ns=1))
            if step % 10 == 0:
                delta = WorldDelta(stamp_ns=step, revision=step // 10, cause=DeltaCause.UPDATE)
                sim.publish(KB_DELTA, delta)

        for step in range(1, 41):
            publish(step)
        first.send_signal(signal.SIGKILL)  # its open chunk dies with it
        first.wait(10)
        wait_for(
            lambda: not router.alive_tokens("refplan/default/health/recorder"), 5, "it is gone"
        )
        for step in range(41, 61):  # no recorder runs
            publish(step)
        second = start_recorder(tmp_path, service_env, router)
        processes.append(second)
        for step in range(61, 81):
            publish(step)

        def last_stamp_ns() -> int:
            status = sim.request(RECORDER_STATUS_QUERY, RecorderStatusQuery())
            return int(status.stamp_ns)

        wait_for(lambda: last_stamp_ns() == 80, 5, "the last tick at the recorder")
        second.send_signal(signal.SIGTERM)
        assert second.wait(10) == 0
    assert sorted(p.name for p in tmp_path.glob("*.mcap")) == ["r.mcap", "r.part2.mcap"]
    run = open_run(tmp_path / "r.part2.mcap")  # any part opens the whole run
    assert [p.path.name for p in run.parts] == ["r.mcap", "r.part2.mcap"]
    assert clock_steps(run.messages) == list(range(1, 81)), "every tick, once, in order"
    deltas = [m for m in run.messages if m.channel.topic == DELTA_KEY]
    assert [m.log_time_ns for m in deltas] == list(range(10, 81, 10))
    assert run.metadata["refplan.run"]["run_id"] == "r"
    assert refplan(["inspect", str(tmp_path / "r.mcap"), "--json"]) == 0
    out = capsys.readouterr().out
    assert '"duplicates"' in out and "r.part2.mcap" in out
