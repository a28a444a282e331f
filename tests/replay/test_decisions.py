"""Decision replay of recorded runs: the same inputs give the same plans, step for step."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from services.pddl import load_domain, load_problem
from services.replay.decisions import replay_decisions

REPO = Path(__file__).resolve().parents[2]
DOMAIN = load_domain(REPO / "domains" / "household" / "domain.pddl")
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-disturbed.mcap"


def test_the_recorded_disturbed_run_replays_to_the_same_plans() -> None:
    problem = load_problem(REPO / "domains" / "household" / "problems" / "fetch-cup.pddl", DOMAIN)
    result = replay_decisions(FIXTURE, problem)
    assert result.same
    assert [p.revision for p in result.replayed] == [0, 2]
    first, second = result.replayed
    assert first.steps[1] == ("grasp", ("omnirob", "cup1", "shelf-left"))
    assert second.steps[1] == ("grasp", ("omnirob", "cup1", "shelf-right"))


def test_replay_tells_when_the_decisions_differ() -> None:
    """Started from another world (the cup on the other shelf), the executor plans
    otherwise, and the replay says so."""
    problem = load_problem(Path(__file__).parent / "data" / "fetch-cup-right.pddl", DOMAIN)
    result = replay_decisions(FIXTURE, problem)
    assert not result.same
    assert result.replayed[0].steps[0] == ("approach", ("omnirob", "shelf-right", "pantry"))


def test_refplan_replay_reports_json_and_exit_code() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", str(FIXTURE), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(done.stdout)
    assert report["same"] and len(report["recorded"]) == 2
