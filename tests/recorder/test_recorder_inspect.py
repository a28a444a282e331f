"""`refplan inspect` on finished, cut-short and broken files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from services.cli.inspect import format_seconds
from services.cli.main import main
from tests.recorder.runs import DT_NS, UNKNOWN_KEY, record_over_memory_bus, sample_run


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("inspect") / "run.mcap"
    record_over_memory_bus(path, sample_run(), chunk_size_bytes=512)
    return path


def test_a_finished_recording(finished: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(finished)]) == 0
    out = capsys.readouterr().out
    assert "state:     finished (summary and index present)" in out
    assert f"sim time:  0.010000000 s .. 0.300000000 s (log_time {DT_NS} .. {30 * DT_NS} ns)" in out
    assert f"messages:  {len(sample_run())} on 7 channels" in out
    assert "foxglove.CompressedImage (jsonschema)  refplan/default/sim/camera/front/image" in out
    assert "application/octet-stream  -" in out and UNKNOWN_KEY in out
    assert "metadata refplan.run:\n  run_id: test-run" in out


def test_json_output(finished: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(finished), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["completeness"] == "finished"
    assert summary["first_log_time_ns"] == DT_NS and summary["last_log_time_ns"] == 30 * DT_NS
    counts = {(c["topic"], c["message_encoding"]): c["message_count"] for c in summary["channels"]}
    assert counts[("refplan/default/sim/clock", "json")] == 30
    assert sum(counts.values()) == summary["message_count"] == len(sample_run())


def test_a_cut_recording_is_read_by_recovery_and_says_so(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cut = tmp_path / "cut.mcap"
    data = finished.read_bytes()
    cut.write_bytes(data[: len(data) // 3])
    assert main(["inspect", str(cut), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["completeness"] == "recovered"
    assert 0 < summary["message_count"] < len(sample_run())
    assert summary["valid_bytes"] <= summary["size_bytes"] == len(cut.read_bytes())
    assert summary["metadata"]["refplan.run"]["run_id"] == "test-run"
    assert main(["inspect", str(cut)]) == 0
    assert "NOT FINISHED (no summary): read by recovery up to byte" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "no such file"), (b"hello", "not an MCAP file"), ("dir", "is a directory")],
)
def test_errors_name_the_file_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes | str | None, message: str
) -> None:
    path = tmp_path / "x.mcap"
    if content == "dir":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    assert main(["inspect", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"refplan inspect: {path}: {message}")


def test_format_seconds_is_exact() -> None:
    assert format_seconds(0) == "0.000000000"
    assert format_seconds(12_500_000_001) == "12.500000001"
