"""The SAPIEN stack as a new user runs it: `refplan up --stack deploy/stacks/sim.toml` (the
simulation at --rate max, one camera rendering) and the README's goal command. With the
shipped disturbance (the cup moved as the grasp starts) the pantry camera sees the cup on
the other shelf, the executor stops the doomed grasp and replans, and the robot puts the
cup on the dining table - in the physics, not only in the kb."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import msgspec
import numpy as np
import pytest

from schemas.camera import CameraInfo, CompressedImage
from schemas.clock import CLOCK, Clock
from schemas.perception import PERCEPTION_SCENE
from schemas.scene3d import SIM_SCENE, SIM_TF, FrameTransforms, SceneUpdate
from schemas.sim import SIM_INPUT, SIM_TRUTH, SimInput, SimTruth
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from services.recorder.recovery import RecordingScan
from services.recorder.wellknown import FOXGLOVE_FRAME_TRANSFORMS, FOXGLOVE_SCENE_UPDATE
from services.replay.resim import resim_recording
from tests.support.foxglove import validator, world_pose
from tests.support.net import client_bus
from tests.support.sim_stack import sim_stack
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

GOAL = "(= (position cup1) dining-table)"  # as in the README
TABLE_TOP_M = 0.72
CUP_HALF_HEIGHT_M = 0.06
TRUTH_PERIOD_STEPS = 50  # the scene's cameras run at 2 Hz of sim time, dt 0.01 s


@dataclass
class Seen:
    """What the simulation published, in order: from the recording (the recorder starts
    before the simulation, so it has all of it)."""

    truth: list[SimTruth] = field(default_factory=list)
    inputs: list[SimInput] = field(default_factory=list)
    events: list[SkillEvent] = field(default_factory=list)
    clock: list[Clock] = field(default_factory=list)
    images: list[CompressedImage] = field(default_factory=list)
    infos: list[CameraInfo] = field(default_factory=list)
    tf: list[FrameTransforms] = field(default_factory=list)
    scene: list[SceneUpdate] = field(default_factory=list)

    @classmethod
    def of(cls, recording: Path) -> Seen:
        seen = cls()
        into: dict[str, tuple[list[Any], type]] = {
            SIM_TRUTH.path: (seen.truth, SimTruth),
            SIM_INPUT.path: (seen.inputs, SimInput),
            SIM_SKILL_EVENTS.path: (seen.events, SkillEvent),
            CLOCK.path: (seen.clock, Clock),
            SIM_TF.path: (seen.tf, FrameTransforms),
            SIM_SCENE.path: (seen.scene, SceneUpdate),
        }
        schemas = {
            SIM_TF.path: FOXGLOVE_FRAME_TRANSFORMS,
            SIM_SCENE.path: FOXGLOVE_SCENE_UPDATE,
            PERCEPTION_SCENE.path: FOXGLOVE_SCENE_UPDATE,
        }
        for message in RecordingScan(recording).messages():
            path = message.channel.topic.split("/", 2)[2]
            if path in schemas:  # valid per Foxglove's own schema, as Foxglove reads it
                validator(schemas[path])(json.loads(message.data))
            if path in into:
                found, kind = into[path]
                found.append(msgspec.json.decode(message.data, type=kind))
            elif path.startswith("sim/camera/"):
                kind = CompressedImage if path.endswith("/image") else CameraInfo
                found = seen.images if kind is CompressedImage else seen.infos
                found.append(msgspec.json.decode(message.data, type=kind))
        return seen


@dataclass
class Run:
    up: Up
    goal: subprocess.CompletedProcess[str]
    seen: Seen
    recording: Path


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Run]:
    tmp_path = tmp_path_factory.mktemp("sim-stack")
    up = Up(tmp_path, sim_stack(tmp_path, cameras="pantry"), services=7)
    try:
        wait_for(up.all_ready, 120, "the seven services ready")
        events: list[SkillEvent] = []
        clock = [0]
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            bus.subscribe(SIM_SKILL_EVENTS, lambda event, _key: events.append(event))
            bus.subscribe(CLOCK, lambda tick, _key: clock.__setitem__(0, tick.step))
            goal = subprocess.run(
                [sys.executable, "-m", "services.cli.main", "goal", "--port", str(up.port), GOAL],
                capture_output=True,
                text=True,
                timeout=240,
            )
            # The goal command ends on the executor's event, which may come before the
            # drop's own; the truth after the drop follows within a frame period.
            wait_for(
                lambda: any(
                    e.action == "drop" and e.status is SkillStatus.SUCCEEDED for e in events
                ),
                10,
                "the drop's end",
            )
            wait_for(
                lambda: clock[0] > max(e.step for e in events) + TRUTH_PERIOD_STEPS,
                10,
                "a truth after the drop",
            )
        up.process.send_signal(signal.SIGTERM)
        up.process.wait(30)
        (recording,) = up.recordings.glob("*.mcap")
        seen = Seen.of(recording)
        yield Run(up, goal, seen, recording)
    except BaseException:
        print(up.output())
        raise
    finally:
        up.close()


def test_the_goal_command_reaches_the_goal_after_a_replan(run: Run) -> None:
    out = run.goal.stdout
    assert run.goal.returncode == 0, out + run.goal.stderr + run.up.output()
    stopped = "(grasp omnirob cup1 shelf-left) stopped: its precondition no longer holds"
    assert f"@0 at revision 2: plan_invalid: {stopped}" in out, out
    assert "(grasp omnirob cup1 shelf-right)" in out
    assert out.rstrip().endswith("reached at revision 7"), out


def test_the_cup_stands_on_the_dining_table_in_the_physics(run: Run) -> None:
    final = run.seen.truth[-1]
    cup = next(o.pose for o in final.objects if o.name == "cup1")
    x, y, z = cup.position
    assert 2.1 <= x <= 2.9 and -0.6 <= y <= 0.6, cup.position  # the table's region
    assert z == pytest.approx(TABLE_TOP_M + CUP_HALF_HEIGHT_M, abs=0.005)
    assert final.held == ""


def test_skill_events_tell_the_physical_story(run: Run) -> None:
    """The grasp into the emptied shelf ends cancelled (by the executor, on the camera's
    delta), not by reaching an empty spot."""
    ended = [
        (e.action, e.args[2], e.status)
        for e in run.seen.events
        if e.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED)
    ]
    assert ended == [
        ("approach", "pantry", SkillStatus.SUCCEEDED),
        ("grasp", "shelf-left", SkillStatus.FAILED),
        ("approach", "pantry", SkillStatus.SUCCEEDED),
        ("grasp", "shelf-right", SkillStatus.SUCCEEDED),
        ("move", "pantry", SkillStatus.SUCCEEDED),
        ("approach", "kitchen", SkillStatus.SUCCEEDED),
        ("drop", "dining-table", SkillStatus.SUCCEEDED),
    ]
    failed = [e.reason for e in run.seen.events if e.status is SkillStatus.FAILED]
    assert failed == ["cancelled"]


def test_inputs_go_out_with_their_steps_in_order(run: Run) -> None:
    inputs = run.seen.inputs
    assert [i.seq for i in inputs] == list(range(len(inputs)))
    assert inputs[0].disturbance is not None  # the script, armed at start-up
    assert inputs[0].disturbance.disturbance_id == "person-moves-cup"
    calls = [i for i in inputs if i.call is not None]
    assert len(calls) == 7
    accepted = {e.skill_id: e.step for e in run.seen.events if e.status is SkillStatus.STARTED}
    assert all(accepted[i.call.skill_id] == i.step for i in calls if i.call is not None)
    assert [i.step for i in inputs] == sorted(i.step for i in inputs)


def test_the_clock_runs_forward_in_sim_time(run: Run) -> None:
    steps = [c.step for c in run.seen.clock]
    assert steps == sorted(steps) and len(set(steps)) == len(steps)
    assert all(c.stamp_ns == c.step * c.dt_ns == c.step * 10_000_000 for c in run.seen.clock)


def test_the_camera_publishes_jpeg_frames_with_their_intrinsics(run: Run) -> None:
    images, infos = run.seen.images, run.seen.infos
    assert len(images) == len(infos) >= 40  # 2 Hz over more than 20 s of sim time
    assert {i.frame_id for i in images} == {"camera/pantry"}
    assert all(i.step % TRUTH_PERIOD_STEPS == 0 and i.format == "jpeg" for i in images)
    frame = cv2.imdecode(np.frombuffer(images[0].data, np.uint8), cv2.IMREAD_COLOR)
    assert frame.shape == (480, 640, 3)
    assert infos[0].width == 640 and infos[0].k[0] > 0
    truth_steps = {t.step for t in run.seen.truth}
    assert {i.step for i in images} <= truth_steps


def test_the_recording_holds_the_simulations_topics(run: Run) -> None:
    topics = {m.channel.topic.split("/", 2)[2] for m in RecordingScan(run.recording).messages()}
    for path in ("sim/truth", "sim/input", "sim/clock", "sim/skill/events", "kb/delta"):
        assert path in topics, path
    assert "sim/camera/pantry/image" in topics and "sim/camera/pantry/info" in topics


def test_the_recording_draws_the_3d_scene_with_foxgloves_schemas(run: Run) -> None:
    """`refplan inspect` names Foxglove's schemas; every message was valid per them (`Seen`)."""
    inspect = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "inspect", "--json", str(run.recording)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert inspect.returncode == 0, inspect.stderr
    channels = {c["topic"].split("/", 2)[2]: c for c in json.loads(inspect.stdout)["channels"]}
    assert channels["sim/tf"]["schema_name"] == "foxglove.FrameTransforms"
    # The camera's detections: listed as JSON with their schema, drawn as boxes in 3D.
    assert channels["perception/objects"]["schema_encoding"] == "jsonschema"
    assert channels["perception/scene"]["schema_name"] == "foxglove.SceneUpdate"
    assert (
        channels["perception/scene"]["message_count"]
        == channels["perception/objects"]["message_count"]
    )
    assert channels["sim/scene"]["schema_name"] == "foxglove.SceneUpdate"
    assert channels["sim/tf"]["schema_encoding"] == "jsonschema"
    assert channels["sim/tf"]["message_count"] == len(run.seen.truth)
    first = run.seen.scene[0]
    ids = {e.id for e in first.entities}
    assert {"furniture/shelf-left", "furniture/shelf-right", "furniture/dining-table"} <= ids
    assert "object/cup1" in ids


def test_every_truth_frame_has_transforms_of_every_object_and_the_base(run: Run) -> None:
    tf_at = {tf.step: tf for tf in run.seen.tf}
    for truth in run.seen.truth:
        tf = tf_at[truth.step]
        for obj in truth.objects:
            pose = world_pose(tf, f"object/{obj.name}")
            assert tuple(float(v) for v in pose.p) == obj.pose.position, (truth.step, obj.name)
        base = world_pose(tf, "robot/base_link")
        assert np.allclose(base.p[:2], truth.base.position[:2], atol=1e-4), truth.step
        assert "camera/pantry" in {t.child_frame_id for t in tf.transforms}


def test_the_fresh_run_re_simulates_bit_exact(run: Run) -> None:
    """With the camera rendering, at --rate max, across processes: every recorded pose."""
    result = resim_recording(run.recording)
    assert result.same, result.difference
    assert result.frames == len(run.seen.truth) and result.inputs == len(run.seen.inputs)
