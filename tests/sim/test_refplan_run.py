"""`refplan run` of the paper's scenario, as `./bootstrap up` runs it (here at --rate max):
the SAPIEN stack starts, the goal goes in through the menus, the scripted person moves
the cup as the grasp starts, the robot replans and delivers it; the command prints the
outcome read from the recording and exits 0."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from services.recorder.runs import open_run

pytestmark = [pytest.mark.integration, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "domains/household/experiments/fetch-cup.toml"


def test_refplan_run_reaches_the_papers_goal_after_a_replan(tmp_path: Path) -> None:
    recordings = tmp_path / "recordings"
    result = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "run", str(PAPER), "--rate", "max", "--json",
         "--recordings", str(recordings)],
        capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    outcome = json.loads(result.stdout)
    assert outcome["outcome"] == "reached", outcome
    assert outcome["scenario"] == "fetch-cup"
    assert outcome["replans"] >= 1
    # The step events the command followed live on the bus (its progress on stderr) are
    # the ones the figures counted from the recording.
    steps = [line for line in result.stderr.splitlines() if " step " in line]
    assert sum("(skill " in line and " done " not in line and " failed " not in line
               for line in steps) == outcome["actions_scheduled"]  # fmt: skip
    assert sum(" done (skill " in line for line in steps) == outcome["actions_succeeded"]
    assert outcome["actions_succeeded"] < outcome["actions_scheduled"]  # the failed grasp
    (disturbance,) = outcome["disturbances"]
    assert disturbance["disturbance_id"] == "person-moves-cup"
    assert 0 < disturbance["applied_sim_s"] < disturbance["dispatched_sim_s"]
    assert disturbance["replan_latency_sim_s"] > 0
    assert disturbance["decision_latency_wall_s"] is not None
    assert outcome["sim_s"] > 0
    assert 0 < outcome["wall_s"] < outcome["run_wall_s"]
    assert outcome["perception_detections"] > 0
    assert outcome["perception_error_p95_mm"] < 10
    recording = Path(outcome["recording"])
    assert recording.parent == recordings and recording.is_file()
    assert Path(outcome["log"]).is_file()
    # The recording carries the files the run was started from: the scenario's.
    metadata = open_run(recording).metadata
    scene = metadata["refplan.input.scene"]
    assert scene["content"] == (REPO / "domains/household/scenes/fetch-cup.toml").read_text()
    script = metadata["refplan.input.disturbances"]["path"]
    assert script.endswith("problems/fetch-cup.disturbances.toml")


def test_refplan_run_refuses_a_bad_scenario_before_starting_anything(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.read_text().replace('menu = ["drop", "the dining table"]', "menu = []"))
    result = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "run", str(bad)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2
    assert str(bad) in result.stderr and "$.goal" in result.stderr
    assert "Traceback" not in result.stderr
