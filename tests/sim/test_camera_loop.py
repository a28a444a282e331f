"""The camera closes the loop on the SAPIEN stack: a person moves the cup while the robot
drives to it; the simulation tells the kb nothing (`--disturbances-seen-by camera`), the
pantry camera sees the cup on the other shelf, perception places it through the kb's
region map, and that delta - not a failed grasp - makes the executor replan the same
goal before the grasp is tried. The recording re-decides the same plans (a step's
deadline no longer depends on the order the executor got the step's effects and its end)."""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

import msgspec
import pytest

from schemas.execution import EXECUTOR_EVENTS, ExecutionEvent, Replanned, ReplanReason
from schemas.perception import PERCEPTION_OBJECTS
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from schemas.world import KB_DELTA, DeltaCause, Fact, WorldDelta
from services.recorder.recovery import RecordingScan
from services.replay.decisions import replay_decisions
from tests.sim.sim_runs import run_goal
from tests.sim.test_sim_stack import Seen
from tests.support.up import Up

pytestmark = [pytest.mark.integration, pytest.mark.slow]

DURING_THE_APPROACH = """
[[disturbances]]
disturbance_id = "person-moves-cup-early"
change = { type = "MoveObject", object = "cup1", to = "shelf-right" }
when = { type = "OnSkill", action = "approach", args = ["omnirob", "shelf-left", "pantry"], status = "started" }
"""


@dataclass
class Run:
    up: Up
    goal: subprocess.CompletedProcess[str]
    recording: Path
    deltas: list[WorldDelta]
    events: list[SkillEvent]
    execution: list[ExecutionEvent]
    seen: Seen


def _decoded(recording: Path) -> tuple[list[WorldDelta], list[SkillEvent], list[ExecutionEvent]]:
    deltas, events, execution = [], [], []
    for message in RecordingScan(recording).messages():
        path = message.channel.topic.split("/", 2)[2]
        if path == KB_DELTA.path:
            deltas.append(msgspec.json.decode(message.data, type=WorldDelta))
        elif path == SIM_SKILL_EVENTS.path:
            events.append(msgspec.json.decode(message.data, type=SkillEvent))
        elif path == EXECUTOR_EVENTS.path:
            execution.append(msgspec.json.decode(message.data, type=ExecutionEvent))
    return deltas, events, execution


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    tmp_path = tmp_path_factory.mktemp("camera-loop")
    goal, recording, up = run_goal(tmp_path, "pantry", script=DURING_THE_APPROACH)
    return Run(up, goal, recording, *_decoded(recording), Seen.of(recording))


def test_the_goal_is_reached_with_the_cup_on_the_table(run: Run) -> None:
    assert run.goal.returncode == 0, run.goal.stdout + run.goal.stderr + run.up.output()
    cup = next(o.pose for o in run.seen.truth[-1].objects if o.name == "cup1")
    assert 2.1 <= cup.position[0] <= 2.9 and -0.6 <= cup.position[1] <= 0.6, cup.position


def test_only_the_camera_told_the_kb_where_the_cup_went(run: Run) -> None:
    assert not [d for d in run.deltas if d.source.startswith("disturbance")]
    moved = [
        d for d in run.deltas if Fact(predicate="position", args=("cup1", "shelf-right")) in d.added
    ]
    (seen,) = moved
    assert seen.cause is DeltaCause.PERCEPTION and not seen.expected and seen.source == "perception"
    first_approach_end = next(
        e for e in run.events if e.action == "approach" and e.status is SkillStatus.SUCCEEDED
    )
    assert seen.stamp_ns < first_approach_end.stamp_ns, "seen while the robot still drove"


def test_the_perception_delta_replans_before_any_grasp_is_tried(run: Run) -> None:
    (seen,) = [d for d in run.deltas if d.cause is DeltaCause.PERCEPTION]
    replans = [e.event for e in run.execution if isinstance(e.event, Replanned)]
    (replan,) = replans
    assert replan.reason is ReplanReason.PLAN_INVALID
    assert replan.detail == "step 2 (grasp omnirob cup1 shelf-left) is no longer applicable"
    assert replan.revision >= seen.revision
    ended = [
        (e.action, e.args[1], e.status)
        for e in run.events
        if e.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED)
    ]
    assert ended == [
        ("approach", "shelf-left", SkillStatus.SUCCEEDED),
        ("approach", "shelf-right", SkillStatus.SUCCEEDED),
        ("grasp", "cup1", SkillStatus.SUCCEEDED),
        ("move", "kitchen", SkillStatus.SUCCEEDED),
        ("approach", "dining-table", SkillStatus.SUCCEEDED),
        ("drop", "cup1", SkillStatus.SUCCEEDED),
    ]
    grasps = [e.args for e in run.events if e.action == "grasp"]
    assert all(args[2] == "shelf-right" for args in grasps), "no grasp at the emptied shelf"


def test_the_recording_re_decides_the_same_plans_from_the_cameras_observations(run: Run) -> None:
    result = replay_decisions(run.recording)
    assert result.same, (result.replies_differ, result.diverged)
    assert len(result.replayed) == 2
    assert result.fed[PERCEPTION_OBJECTS.path] > 0
    assert result.replayed[1].steps[0] == ("approach", ("omnirob", "shelf-right", "pantry"))
