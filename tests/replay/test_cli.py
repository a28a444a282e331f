"""`refplan replay` as a user meets it: no flags, one-line errors, exit codes 0 / 1 / 2."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from services.scenarios import household
from tests.replay.rewrite import messages_of, write_recording

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-disturbed.mcap"


def replay(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=REPO,
    )


def assert_one_line_error(done: subprocess.CompletedProcess[str], *words: str) -> None:
    assert done.returncode == 2, done.stdout + done.stderr
    assert "Traceback" not in done.stderr + done.stdout
    (line,) = done.stderr.splitlines()
    assert line.startswith("refplan replay: ")
    for word in words:
        assert word in line, line


def test_a_missing_file(tmp_path: Path) -> None:
    assert_one_line_error(replay(str(tmp_path / "nope.mcap")), "nope.mcap", "no such file")


def test_a_file_that_is_not_a_recording() -> None:
    assert_one_line_error(replay("README.md"), "README.md", "not an MCAP file")


def test_a_recording_without_metadata(tmp_path: Path) -> None:
    messages, _ = messages_of(FIXTURE)
    bare = write_recording(tmp_path / "bare.mcap", messages, {})
    assert_one_line_error(replay(str(bare)), "bare.mcap", "no metadata")


def test_a_recording_that_does_not_say_its_inputs(tmp_path: Path) -> None:
    messages, metadata = messages_of(FIXTURE)
    old = {k: v for k, v in metadata.items() if not k.startswith("refplan.input.")}
    path = write_recording(tmp_path / "old.mcap", messages, old)
    assert_one_line_error(
        replay(str(path)), "domain and problem", "refplan.input.domain", "--domain FILE"
    )


def test_a_bad_problem_file_is_named_with_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem p) (:domain household) (:objects cup1 - nothing))\n")
    assert_one_line_error(replay(str(FIXTURE), "--problem", str(bad)), "bad.pddl:1:")


def test_another_world_says_different_without_a_traceback(tmp_path: Path) -> None:
    """Before: in a generated household without the recorded goal's cup, the executor
    refused the recorded goal and replay died with a `RequestError` traceback."""
    problem = tmp_path / "h2.pddl"
    problem.write_text(household.generate(2, 5).to_pddl())
    assert "cup1" not in problem.read_text()
    done = replay(str(FIXTURE), "--problem", str(problem))
    assert done.returncode == 1, done.stdout + done.stderr
    assert "Traceback" not in done.stderr + done.stdout
    lines = done.stdout.splitlines()
    assert "DIFFERENT" in lines[0]
    assert re.search(
        r"input \d+ \(executor/goal\): accepted in the recording, refused", done.stdout
    )


def test_same_plans_exit_zero() -> None:
    done = replay(str(FIXTURE))
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.splitlines()[0].endswith("2 plans recorded, 2 replayed: same")
