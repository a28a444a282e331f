"""The recorder as a process on a real Zenoh router: SIGTERM finishes the file, SIGKILL
leaves a file that recovery reads up to its last complete chunk."""

from __future__ import annotations

import datetime
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from mcap.reader import make_reader

from schemas.camera import CAMERA_IMAGE
from schemas.clock import CLOCK, Clock
from services.recorder.channels import JSON_ENCODING, RAW_ENCODING
from services.recorder.provenance import RUN_METADATA
from services.recorder.recovery import Completeness, RecordedMessage, RecordingScan
from services.runtime.codec import encode
from services.runtime.zenoh_bus import ZenohBus
from tests.recorder.runs import GARBAGE, UNKNOWN_KEY, sample_run
from tests.support.net import client_bus
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration

CHUNK_KIB = 4
# Mcap message record: opcode 1 + length 8 + channel 2 + sequence 4 + two times 16 bytes.
MESSAGE_RECORD_OVERHEAD_BYTES = 31
CLOCK_KEY = CLOCK.key("default")


def start_recorder(
    out: Path, env: dict[str, str], router: ZenohBus, flush_period_s: float
) -> subprocess.Popen[bytes]:
    command = [sys.executable, "-m", "services.recorder", "--out", str(out), "--name", "test"]
    command += ["--chunk-kib", str(CHUNK_KIB), "--flush-period-s", str(flush_period_s)]
    log = (out.parent / "recorder.log").open("wb")
    process = subprocess.Popen(command, env=env, stderr=log)
    log.close()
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


def clock_steps(messages: list[RecordedMessage]) -> list[int]:
    return [
        m.log_time_ns
        for m in messages
        if m.channel.topic == CLOCK_KEY and m.channel.message_encoding == JSON_ENCODING
    ]


def readable_clock_steps(path: Path) -> list[int]:
    return clock_steps(RecordingScan(path).read_all())


def test_sigterm_finishes_an_indexed_file_with_everything(
    tmp_path: Path,
    router: ZenohBus,
    service_env: dict[str, str],
    processes: list[subprocess.Popen[bytes]],
) -> None:
    out = tmp_path / "run.mcap"
    recorder = start_recorder(out, service_env, router, flush_period_s=0.1)
    processes.append(recorder)
    sent = sample_run(steps=200)
    with client_bus(router.endpoint) as client:  # type: ignore[attr-defined]
        for message in sent:
            client.put_raw(message.key, message.payload)
        wait_for(lambda: len(readable_clock_steps(out)) == 200, 10, "200 ticks on disk")
    recorder.send_signal(signal.SIGTERM)
    assert recorder.wait(10) == 0
    with out.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.chunk_indexes and summary.statistics.chunk_count > 1
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    scan = RecordingScan(out)
    messages = scan.read_all()
    assert scan.completeness is Completeness.FINISHED
    assert clock_steps(messages) == [s.log_time_ns for s in sent if s.key == CLOCK_KEY][:200]
    recorded = {(m.channel.topic, m.channel.message_encoding, m.data) for m in messages}
    assert (UNKNOWN_KEY, RAW_ENCODING, GARBAGE) in recorded
    assert sum(CAMERA_IMAGE.key("default", "front") == t for t, _, _ in recorded) == 20
    assert any(t == "refplan/default/log/recorder" for t, _, _ in recorded), "own log recorded"
    assert metadata[RUN_METADATA]["run_id"] == "run"
    assert metadata[RUN_METADATA]["git_commit"] != ""


def test_sigkill_loses_at_most_the_open_chunk(
    tmp_path: Path,
    router: ZenohBus,
    service_env: dict[str, str],
    processes: list[subprocess.Popen[bytes]],
) -> None:
    out = tmp_path / "killed.mcap"
    # No timed flush within the test: only full chunks reach the file.
    recorder = start_recorder(out, service_env, router, flush_period_s=600)
    processes.append(recorder)
    ticks = [encode(Clock(stamp_ns=step, step=step, dt_ns=1)) for step in range(1, 1001)]
    per_chunk_max = CHUNK_KIB * 1024 // (min(map(len, ticks)) + MESSAGE_RECORD_OVERHEAD_BYTES) + 1
    with client_bus(router.endpoint) as client:  # type: ignore[attr-defined]
        for payload in ticks:
            client.put_raw(CLOCK_KEY, payload)
        wait_for(
            lambda: len(readable_clock_steps(out)) >= len(ticks) - per_chunk_max,
            10,
            "all but the open chunk on disk",
        )
    recorder.send_signal(signal.SIGKILL)
    recorder.wait(10)
    scan = RecordingScan(out)
    steps = clock_steps(scan.read_all())
    assert scan.completeness is Completeness.RECOVERED
    assert steps == list(range(1, len(steps) + 1)), "a gapless prefix"
    assert len(ticks) - per_chunk_max <= len(steps) <= len(ticks)
    assert scan.metadata[RUN_METADATA]["run_id"] == "killed"


def test_a_restarted_recorder_continues_the_run_in_a_part_file(tmp_path: Path) -> None:
    from services.recorder.__main__ import build_parser, config_from_args

    args = build_parser().parse_args(["--dir", str(tmp_path), "--name", "s", "--run-id", "r"])
    started = datetime.datetime(2026, 1, 1, tzinfo=datetime.UTC)
    assert config_from_args(args, started).path == tmp_path / "r.mcap"
    (tmp_path / "r.mcap").write_bytes(b"")
    assert config_from_args(args, started).path == tmp_path / "r.part2.mcap"
    (tmp_path / "r.part2.mcap").write_bytes(b"")
    assert config_from_args(args, started).path == tmp_path / "r.part3.mcap"
