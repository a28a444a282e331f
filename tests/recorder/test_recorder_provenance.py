"""The recording's metadata carries the files the run is decided from: their text (so the
recording alone replays on another machine), or for a large or binary file its path and
hash."""

from __future__ import annotations

import datetime
import hashlib
from pathlib import Path

import pytest

from services.recorder import __main__ as recorder_main
from services.recorder import provenance
from services.recorder.errors import RecorderError
from services.recorder.provenance import INPUT_METADATA_PREFIX, input_record

STARTED = datetime.datetime(2026, 1, 1, tzinfo=datetime.UTC)


def test_a_text_input_is_recorded_whole_with_its_hash(tmp_path: Path) -> None:
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain d))\n")
    record = input_record(problem)
    assert record["content"] == problem.read_text()
    assert record["sha256"] == hashlib.sha256(problem.read_bytes()).hexdigest()
    assert record["path"] == str(problem.resolve())
    assert record["size_bytes"] == str(problem.stat().st_size)


def test_a_large_or_binary_input_is_recorded_by_path_and_hash(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    binary = tmp_path / "mesh.bin"
    binary.write_bytes(b"\xff\xfe\x00mesh")
    assert "content" not in input_record(binary)
    large = tmp_path / "scene.toml"
    large.write_text("x = 1\n" * 10)
    monkeypatch.setattr(provenance, "INLINE_LIMIT_BYTES", 20)
    record = input_record(large)
    assert "content" not in record and record["sha256"]


def test_an_unreadable_input_is_an_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(RecorderError, match=r"run input '.*nope.pddl': cannot read"):
        input_record(tmp_path / "nope.pddl")


def test_the_recorder_records_each_input_it_is_given(tmp_path: Path) -> None:
    domain = tmp_path / "domain.pddl"
    domain.write_text("(define (domain d))\n")
    args = recorder_main.build_parser().parse_args(
        ["--out", str(tmp_path / "run.mcap"), "--input", f"domain={domain}"]
    )
    metadata = recorder_main.config_from_args(args, STARTED).metadata
    assert metadata[INPUT_METADATA_PREFIX + "domain"]["content"] == domain.read_text()


def test_a_recorder_given_a_missing_input_refuses_to_start_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.mcap"
    code = recorder_main.main(["--out", str(out), "--input", f"problem={tmp_path / 'x.pddl'}"])
    assert code == 2 and not out.exists()
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("recorder: run input") and "x.pddl" in line


def test_files_of_the_checkout_are_named_as_on_every_machine(tmp_path: Path) -> None:
    from services.recorder.provenance import REPO_ROOT, portable_path, resolve_recorded

    domain = REPO_ROOT / "domains" / "household" / "domain.pddl"
    assert portable_path(domain) == "domains/household/domain.pddl"
    assert resolve_recorded("domains/household/domain.pddl") == domain
    outside = tmp_path / "mine.pddl"
    assert portable_path(outside) == str(outside.resolve())
    assert resolve_recorded(str(outside)) == outside


def test_the_committed_fixtures_name_no_path_of_the_machine_that_made_them() -> None:
    from services.recorder.provenance import REPO_ROOT
    from services.recorder.runs import open_run

    for fixture in sorted((REPO_ROOT / "recordings" / "fixtures").glob("*.mcap")):
        for name, record in open_run(fixture).metadata.items():
            for key, value in record.items():
                if key == "path":
                    assert not Path(value).is_absolute(), f"{fixture.name}: {name}.{key} = {value}"
