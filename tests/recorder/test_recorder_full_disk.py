"""A full disk: the recorder keeps running, says it drops messages and why, and records
again in a new part once there is room; it never leaves an empty part file."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from schemas.clock import CLOCK, Clock
from schemas.health import HEALTH
from schemas.recorder import (
    RECORDER_STATUS,
    RECORDER_STATUS_QUERY,
    RecorderStatus,
    RecorderStatusQuery,
    RecordingState,
)
from services.recorder.errors import RecorderError
from services.recorder.runs import open_run
from services.recorder.service import SERVICE_NAME, RecorderConfig, record
from services.recorder.writer import RunWriter
from services.runtime.lifecycle import ServiceContext
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.kb.tiny_disk import TinyDisk
from tests.recorder.runs import METADATA, NAMESPACE
from tests.support.waiting import wait_for

CLOCK_TOPIC = CLOCK.key(NAMESPACE)


def test_a_recording_that_cannot_start_leaves_no_file(tiny_disk: TinyDisk) -> None:
    tiny_disk.fill()
    path = tiny_disk.path / "run.mcap"
    with pytest.raises(RecorderError, match=r"run\.mcap: cannot start: No space left"):
        RunWriter.create(path, metadata={"big": {"x": "y" * 20_000}})
    assert not path.exists()


def test_a_full_disk_drops_messages_says_why_and_recording_resumes(tiny_disk: TinyDisk) -> None:
    network = MemoryNetwork()
    path = tiny_disk.path / "run.mcap"
    recorder_bus = MemoryBus(network, namespace=NAMESPACE, service=SERVICE_NAME)
    ctx = ServiceContext(name=SERVICE_NAME, bus=recorder_bus)
    config = RecorderConfig(path=path, metadata=METADATA, chunk_size_bytes=256, flush_period_s=0.05)
    failures: list[BaseException] = []

    def run() -> None:
        try:
            record(ctx, config)
        except BaseException as error:
            failures.append(error)

    thread = threading.Thread(target=run)
    thread.start()
    wait_for(lambda: network.tokens.get(HEALTH.key(NAMESPACE, SERVICE_NAME), 0) > 0, 5, "ready")
    announced: list[RecorderStatus] = []
    sim = MemoryBus(network, namespace=NAMESPACE, service="sim")
    sim.subscribe(RECORDER_STATUS, lambda status, _key: announced.append(status))

    def status() -> RecorderStatus:
        reply: RecorderStatus = sim.request(RECORDER_STATUS_QUERY, RecorderStatusQuery())
        return reply

    def tick(step: int) -> None:
        sim.publish(CLOCK, Clock(stamp_ns=step, step=step, dt_ns=1))

    try:
        for step in range(1, 51):
            tick(step)
        wait_for(lambda: len(clock_steps(path)) == 50, 5, "the first ticks on disk")
        tiny_disk.fill()
        step = 50
        while status().state is RecordingState.RECORDING and step < 5_000:
            step += 1
            tick(step)
        dropping = status()
        assert dropping.state is RecordingState.DROPPING, "the disk filled up"
        assert "No space left on device" in dropping.reason and "run.mcap" in dropping.reason
        for _ in range(20):  # lost: there is no room for them
            step += 1
            tick(step)
        wait_for(lambda: status().dropped >= 20, 5, "dropped messages counted")
        assert thread.is_alive() and not failures, "the recorder keeps running"
        assert [p.name for p in tiny_disk.path.glob("*.mcap")] == ["run.mcap"], "no empty parts"
        tiny_disk.free()
        again = wait_for(lambda: status().state is RecordingState.RECORDING and status(), 5, "room")
        assert again.path == str(tiny_disk.path / "run.part2.mcap") and again.reason == ""
        later = list(range(step + 1, step + 31))
        for later_step in later:
            tick(later_step)
        wait_for(lambda: status().recorded >= dropping.recorded + 30, 5, "later ticks recorded")
    finally:
        ctx.stop.set()
        thread.join(10)
        sim.close()
        recorder_bus.close()
    assert not failures
    states = [s.state for s in announced]
    assert states == [RecordingState.DROPPING, RecordingState.RECORDING]
    steps = clock_steps(path)
    assert steps[:50] == list(range(1, 51)), "what was on disk before the disk filled"
    assert steps[-30:] == later, "recorded again once there was room"
    assert steps == sorted(steps)


def clock_steps(path: Path) -> list[int]:
    return [m.log_time_ns for m in open_run(path) if m.channel.topic == CLOCK_TOPIC]
