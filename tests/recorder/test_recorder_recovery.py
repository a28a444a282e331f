"""Crash recovery: a file cut anywhere reads back as a prefix of what was written."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.recorder.errors import RecordingReadError
from services.recorder.recovery import Completeness, RecordingScan
from services.recorder.writer import RunWriter
from tests.recorder.runs import METADATA, record_over_memory_bus, sample_run

CHUNK_SIZE_BYTES = 512


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("recovery") / "run.mcap"
    record_over_memory_bus(path, sample_run(), chunk_size_bytes=CHUNK_SIZE_BYTES)
    return path


def test_a_finished_file_reads_completely(finished: Path) -> None:
    scan = RecordingScan(finished)
    messages = scan.read_all()
    assert scan.completeness is Completeness.FINISHED
    assert [m.data for m in messages] == [s.payload for s in sample_run()]
    assert scan.metadata == METADATA
    assert scan.stop_reason == ""


def test_a_file_cut_anywhere_yields_a_prefix_and_never_raises(
    finished: Path, tmp_path: Path
) -> None:
    data = finished.read_bytes()
    written = [s.payload for s in sample_run()]
    cut_path = tmp_path / "cut.mcap"
    seen_counts = set()
    for cut in [*range(8, len(data), 37), *range(len(data) - 40, len(data))]:
        cut_path.write_bytes(data[:cut])
        scan = RecordingScan(cut_path)
        read = [m.data for m in scan.messages()]
        assert read == written[: len(read)], f"cut at byte {cut}"
        assert scan.completeness is Completeness.RECOVERED
        assert scan.stop_reason and scan.valid_bytes <= cut
        seen_counts.add(len(read))
    assert len(seen_counts) > 5, "cuts land in many different chunks"


def test_an_unfinished_writer_loses_only_its_open_chunk(tmp_path: Path) -> None:
    """What a SIGKILL leaves: everything the writer emitted is in the OS, the open chunk
    is not; `flush()` closes the open chunk."""
    path = tmp_path / "killed.mcap"
    sent = sample_run()
    writer = RunWriter.create(path, metadata=METADATA, chunk_size_bytes=CHUNK_SIZE_BYTES)
    for message in sent:
        writer.write(message.key, message.payload)
    before_flush = RecordingScan(path).read_all()
    assert 0 < len(before_flush) < len(sent)
    open_chunk_bytes = sum(len(s.payload) for s in sent[len(before_flush) :])
    assert open_chunk_bytes <= CHUNK_SIZE_BYTES + max(len(s.payload) for s in sent)
    writer.flush()
    scan = RecordingScan(path)
    assert [m.data for m in scan.read_all()] == [s.payload for s in sent]
    assert scan.completeness is Completeness.RECOVERED and scan.metadata == METADATA
    writer.finish()
    scan = RecordingScan(path)
    assert len(scan.read_all()) == len(sent) and scan.completeness is Completeness.FINISHED


@pytest.mark.parametrize(
    ("content", "reason"),
    [(None, "no such file"), (b"", "not an MCAP file"), (b"PK\x03\x04 a zip", "not an MCAP file")],
)
def test_what_is_not_a_recording_is_named(
    tmp_path: Path, content: bytes | None, reason: str
) -> None:
    path = tmp_path / "thing.mcap"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(RecordingReadError, match=reason) as error:
        RecordingScan(path)
    assert str(path) in str(error.value)
