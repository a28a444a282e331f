"""The closed loop over real processes: kb, planner (Fast Downward), symbolic skills,
executor and recorder under `refplan up`, with the paper's disturbance."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from schemas.execution import GoalFailed, GoalReached, Replanned, StepStarted
from schemas.goals import PddlGoal
from schemas.plans import PlanOutcome
from services.recorder.recovery import Completeness, RecordingScan
from services.replay.decisions import replay_decisions
from tests.executor.loop import FETCH
from tests.support.closed_loop import GoalWatcher, closed_loop_stack
from tests.support.net import client_bus
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")
ORIGINAL_PLAN = 5
MOVE_CUP_ON_GRASP = """
[[disturbances]]
disturbance_id = "person-moves-cup"
change = { type = "MoveObject", object = "cup1", to = "shelf-right" }
when = { type = "OnSkill", action = "grasp", status = "started" }
"""
PUT_CUP_ON_TABLE = """
[[disturbances]]
disturbance_id = "person-serves-cup"
change = { type = "MoveObject", object = "cup1", to = "dining-table" }
when = { type = "OnSkill", action = "grasp", status = "started" }
"""


def start(tmp_path: Path, disturbances: str, step_period_s: float = 0.005) -> Up:
    up = Up(tmp_path, closed_loop_stack(tmp_path, disturbances, step_period_s), services=6)
    try:
        wait_for(up.all_ready, 90, "the six services ready")
    except AssertionError:
        output = up.output()
        up.close()
        raise AssertionError(output) from None
    return up


def test_the_papers_disturbance_costs_exactly_two_extra_actions(tmp_path: Path) -> None:
    up = start(tmp_path, MOVE_CUP_ON_GRASP)
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            watcher = GoalWatcher(bus)
            watcher.submit("fetch", CUP_ON_TABLE)
            end = wait_for(lambda: watcher.ended("fetch"), 60, "the goal to end")
            assert isinstance(end, GoalReached), watcher.kinds("fetch")
            steps = [e for e in watcher.of("fetch") if isinstance(e, StepStarted)]
            assert len(steps) == ORIGINAL_PLAN + 2
            assert sum(isinstance(e, Replanned) for e in watcher.of("fetch")) == 1
    finally:
        up.process.send_signal(signal.SIGTERM)
        up.process.wait(15)
        up.close()
    (recording,) = up.recordings.glob("*.mcap")
    topics = {m.channel.topic for m in RecordingScan(recording).messages()}
    for key in ("executor/events", "kb/delta", "sim/skill/events", "rpc/planner", "rpc/kb"):
        assert any(t.endswith(key) for t in topics), key
    # Decision replay: the recorded inputs, fed to fresh in-process services, give the
    # same plans, step for step.
    replay = replay_decisions(recording, FETCH)
    assert replay.same and len(replay.replayed) == 2


def test_goal_made_true_by_the_world_ends_at_once_and_impossible_goals_fail_fast(
    tmp_path: Path,
) -> None:
    up = start(tmp_path, PUT_CUP_ON_TABLE)
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            watcher = GoalWatcher(bus)
            watcher.submit("served", CUP_ON_TABLE)
            end = wait_for(lambda: watcher.ended("served"), 60, "the goal to end")
            assert isinstance(end, GoalReached) and end.by_world
            assert sum(isinstance(e, StepStarted) for e in watcher.of("served")) == 2

            watcher.submit(
                "impossible", PddlGoal(pddl="(and (arm-empty omnirob) (= (position cup1) omnirob))")
            )
            failed = wait_for(lambda: watcher.ended("impossible"), 30, "the failure")
            assert isinstance(failed, GoalFailed) and failed.outcome is PlanOutcome.UNSOLVABLE
            assert "unreachable" in failed.reason
    finally:
        up.close()


@pytest.mark.parametrize("victim", ["kb", "planner", "executor"])
def test_a_killed_service_is_restarted_and_the_goal_still_reached(
    tmp_path: Path, victim: str
) -> None:
    up = start(tmp_path, MOVE_CUP_ON_GRASP, step_period_s=0.02)
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            watcher = GoalWatcher(bus)
            watcher.submit("fetch", CUP_ON_TABLE)
            wait_for(
                lambda: sum(isinstance(e, StepStarted) for e in watcher.of("fetch")) >= 2,
                30,
                "the second step to start",
            )
            os.kill(up.services()[victim]["pid"], signal.SIGKILL)
            wait_for(
                lambda: up.services().get(victim, {}).get("restarts") == 1,
                10,
                f"{victim} restarted",
            )
            end = wait_for(lambda: watcher.ended("fetch"), 90, "the goal to end")
            assert isinstance(end, GoalReached), watcher.kinds("fetch")
            # Skill ids are never reused, and steps are numbered on across the restart.
            starts = [e for e in watcher.of("fetch") if isinstance(e, StepStarted)]
            ids = [e.skill_id for e in starts]
            assert len(ids) == len(set(ids)), ids
            numbers = [e.number for e in starts]
            assert numbers == sorted(set(numbers)) and numbers[0] == 1, numbers
            if victim == "executor":
                assert any(i.startswith("fetch~1/") for i in ids), ids
    finally:
        up.process.send_signal(signal.SIGTERM)
        up.process.wait(15)
        up.close()
    (recording,) = up.recordings.glob("*.mcap")
    scan = RecordingScan(recording)
    assert sum(1 for _ in scan.messages()) > 100
    assert scan.completeness is Completeness.FINISHED, "the recorder was stopped, not killed"


def test_a_goal_formulated_in_a_menu_session_is_executed(tmp_path: Path) -> None:
    """The user's path: menus on the goals service, then the executor runs the goal."""
    up = start(tmp_path, "")
    try:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "services.cli.main",
                "session",
                "--port",
                str(up.port),
                "--choose",
                "drop",
                "--choose",
                "the dining table",
                "--submit",
                "--id",
                "menu",
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        assert "put the cup on the dining table" in done.stdout
        assert done.stdout.rstrip().endswith("menu reached at revision 5")
    finally:
        up.close()
