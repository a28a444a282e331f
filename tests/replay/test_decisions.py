"""Decision replay of recorded runs: the same inputs give the same plans, step for step;
the recording alone says what the run was decided from."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from schemas.errors import ErrorCode, ErrorReply
from schemas.execution import EXECUTOR_GOAL, CancelGoal
from schemas.rpc import RPC_EXCHANGE, Exchange
from services.pddl import load_domain, load_problem
from services.recorder.provenance import INPUT_METADATA_PREFIX
from services.replay.decisions import replay_decisions
from services.replay.errors import ReplayError
from services.runtime.codec import encode
from tests.replay.rewrite import messages_of, split_run, write_recording

REPO = Path(__file__).resolve().parents[2]
DOMAIN = load_domain(REPO / "domains" / "household" / "domain.pddl")
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-disturbed.mcap"
FIXTURE_FED = {"executor/goal": 1, "kb/update": 7, "sim/skill/events": 14, "sim/clock": 158}
FIXTURE_INPUTS = sum(FIXTURE_FED.values())


def test_the_recorded_disturbed_run_replays_to_the_same_plans_from_the_recording_alone() -> None:
    result = replay_decisions(FIXTURE)
    assert result.same
    assert [p.revision for p in result.replayed] == [0, 2]
    first, second = result.replayed
    assert first.steps[1] == ("grasp", ("omnirob", "cup1", "shelf-left"))
    assert second.steps[1] == ("grasp", ("omnirob", "cup1", "shelf-right"))
    assert result.services == ("kb", "planner", "executor", "goals")
    assert result.fed == FIXTURE_FED


def test_replay_tells_when_the_decisions_differ() -> None:
    """Started from another world (the cup on the other shelf), the executor plans
    otherwise, and the replay says so."""
    problem = load_problem(Path(__file__).parent / "data" / "fetch-cup-right.pddl", DOMAIN)
    result = replay_decisions(FIXTURE, problem)
    assert not result.same
    assert result.replayed[0].steps[0] == ("approach", ("omnirob", "shelf-right", "pantry"))
    # The robot's recorded answers run out: the replay says which call it never made.
    assert result.diverged and "sim/skill" in result.diverged[0]


def _with_cancel(tmp_path: Path, recorded_ok: bool) -> Path:
    """The fixture with a cancel of its goal after it ended, as the executor mirrors it."""
    messages, metadata = messages_of(FIXTURE)
    key = EXECUTOR_GOAL.key("default")
    reply = (
        {"stamp_ns": 0, "goal_id": "g1"}
        if recorded_ok
        else json.loads(encode(ErrorReply(code=ErrorCode.NOT_FOUND, detail="no active goal")))
    )
    exchange = Exchange(
        service="executor",
        key=key,
        ok=recorded_ok,
        request=json.loads(encode(CancelGoal(goal_id="g1"))),
        reply=reply,
    )
    messages.append((RPC_EXCHANGE.key("default", "executor"), encode(exchange)))
    return write_recording(tmp_path / "cancelled.mcap", messages, metadata)


def test_a_recorded_cancel_is_fed_to_the_executor(tmp_path: Path) -> None:
    """Before: `ValidationError: Invalid value 'CancelGoal'` on any recording with a cancel."""
    result = replay_decisions(_with_cancel(tmp_path, recorded_ok=False))
    assert result.fed["executor/goal"] == 2
    assert result.same, result.replies_differ


def test_a_request_answered_otherwise_than_recorded_makes_the_replay_differ(
    tmp_path: Path,
) -> None:
    result = replay_decisions(_with_cancel(tmp_path, recorded_ok=True))
    assert not result.same
    assert result.recorded == result.replayed
    (line,) = result.replies_differ
    assert "executor/goal" in line and "accepted in the recording, refused in replay" in line


def test_the_parts_of_a_run_are_replayed_as_one(tmp_path: Path) -> None:
    """A restarted recorder continues in `<run>.part2.mcap`: replay reads every part, from
    whichever part it is given."""
    count = len(messages_of(FIXTURE)[0])
    parts = split_run(FIXTURE, tmp_path, "run", at=[count // 3, 2 * count // 3])
    assert [p.name for p in parts] == ["run.mcap", "run.part2.mcap", "run.part3.mcap"]
    for given in (parts[0], parts[2]):
        result = replay_decisions(given)
        assert result.same and result.inputs == FIXTURE_INPUTS
        assert len(result.recorded) == 2


def test_a_recording_without_its_inputs_says_what_is_missing(tmp_path: Path) -> None:
    messages, metadata = messages_of(FIXTURE)
    bare = {k: v for k, v in metadata.items() if k != INPUT_METADATA_PREFIX + "problem"}
    path = write_recording(tmp_path / "bare.mcap", messages, bare)
    with pytest.raises(ReplayError, match=r"which problem the run used .*--problem FILE"):
        replay_decisions(path)


def test_an_input_stored_by_path_is_read_from_there_and_checked(tmp_path: Path) -> None:
    messages, metadata = messages_of(FIXTURE)
    problem = tmp_path / "fetch-cup.pddl"
    problem.write_text(metadata[INPUT_METADATA_PREFIX + "problem"]["content"])
    record = dict(metadata[INPUT_METADATA_PREFIX + "problem"], path=str(problem))
    del record["content"]
    by_path = {**metadata, INPUT_METADATA_PREFIX + "problem": record}
    path = write_recording(tmp_path / "by-path.mcap", messages, by_path)
    assert replay_decisions(path).same
    problem.write_text(problem.read_text() + "\n; edited\n")
    with pytest.raises(ReplayError, match="has changed since the run"):
        replay_decisions(path)
    problem.unlink()
    with pytest.raises(ReplayError, match="cannot be read"):
        replay_decisions(path)


def test_refplan_replay_needs_no_flags_and_reports_json() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", str(FIXTURE), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(done.stdout)
    assert report["same"] and len(report["recorded"]) == 2
    assert report["inputs"] == FIXTURE_INPUTS and not report["diverged"]
