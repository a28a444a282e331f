"""Re-simulation: `refplan replay FILE --resim` rebuilds the scene from the recording,
re-applies the recorded inputs at their steps and compares every recorded pose bit for
bit. The committed fixture (the paper's disturbed fetch on the SAPIEN stack, made by
`python -m tests.sim.sim_runs`) re-simulates exactly; a recording with one input or one
pose changed is caught at the first difference, named."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import msgspec
import pytest

from schemas.sim import SimInput, SimTruth
from schemas.world import DeltaCause, WorldDelta
from services.replay.resim import resim_recording
from tests.replay.rewrite import messages_of, write_recording
from tests.sim.sim_runs import FIXTURE

pytestmark = pytest.mark.integration
FRAME_STEPS = 50  # the scene's cameras: 2 Hz at dt 0.01 s
# What decision replay feeds from the fixture (re-recording it changes the clock's and the
# camera's counts): the pantry camera's observations among them.
SIM_FIXTURE_FED = {
    "sim/clock": 940,
    "perception/objects": 88,
    "executor/goal": 1,
    "kb/update": 6,
    "sim/skill/events": 14,
}


def rewritten(tmp_path: Path, topic: str, change: object) -> Path:
    """The fixture with the first message on `topic` that `change` alters replaced."""
    messages, metadata = messages_of(FIXTURE)
    for index, (key, payload) in enumerate(messages):
        if key.endswith(topic):
            changed = change(payload)  # type: ignore[operator]
            if changed is not None:
                messages[index] = (key, changed)
                break
    else:
        raise AssertionError(f"nothing on {topic} to change")
    return write_recording(tmp_path / "tampered.mcap", messages, metadata)


def test_the_committed_recording_re_simulates_bit_exact() -> None:
    assert FIXTURE.stat().st_size < 5 * 1024 * 1024
    done = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", str(FIXTURE), "--resim", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(done.stdout)
    truths = sum(1 for key, _ in messages_of(FIXTURE)[0] if key.endswith("/sim/truth"))
    assert result["same"] and result["difference"] is None
    assert result["frames"] == truths > 80  # 2 Hz over the fetch's ~40 s of sim time
    # The scripted disturbance, seven skill calls and the cancel of the doomed grasp.
    assert result["inputs"] == 9


def test_the_committed_recording_is_re_decided_to_the_same_plans() -> None:
    """Decision replay of the SAPIEN run too: the kb, planner and executor rebuilt from
    its metadata, fed its inputs, start the same plans step for step. The kb learns where
    the person put the cup only from the recorded camera observations (the simulation
    reported no disturbance), so the replan at revision 2 is perception's."""
    from services.replay.decisions import replay_decisions

    deltas = [
        msgspec.json.decode(payload, type=WorldDelta)
        for key, payload in messages_of(FIXTURE)[0]
        if key.endswith("/kb/delta")
    ]
    assert not [d for d in deltas if d.source.startswith("disturbance")]
    assert [d.revision for d in deltas if d.cause is DeltaCause.PERCEPTION] == [2]
    result = replay_decisions(FIXTURE)
    assert result.same and len(result.replayed) == 2, (result.replies_differ, result.diverged)
    assert [p.revision for p in result.replayed] == [0, 2]
    assert result.replayed[1].steps[0] == ("approach", ("omnirob", "shelf-right", "pantry"))
    assert result.fed == SIM_FIXTURE_FED


def test_an_input_one_step_late_is_caught_at_the_first_frame_after_it(tmp_path: Path) -> None:
    """The first grasp one step later: the arm starts one step later and the person moves
    the cup (on that grasp's start) one step later - seen at the next frame, in the cup
    or in the robot (which of them differs first depends on the recorded run's timing)."""
    moved: list[int] = []

    def later(payload: bytes) -> bytes | None:
        taken = msgspec.json.decode(payload, type=SimInput)
        if taken.call is None or taken.call.action != "grasp":
            return None
        moved.append(taken.step)
        return msgspec.json.encode(msgspec.structs.replace(taken, step=taken.step + 1))

    result = resim_recording(rewritten(tmp_path, "sim/input", later))
    difference = result.difference
    assert difference is not None and not result.same
    assert difference.step == (moved[0] // FRAME_STEPS + 1) * FRAME_STEPS, difference
    assert difference.what.startswith(("cup1 ", "robot ")), difference
    assert result.frames == moved[0] // FRAME_STEPS  # every frame before it was equal


def test_a_recorded_pose_off_by_one_bit_is_reported_with_both_values(tmp_path: Path) -> None:
    def nudged(payload: bytes) -> bytes | None:
        truth = msgspec.json.decode(payload, type=SimTruth)
        if truth.step < 1000:
            return None
        cup = truth.objects[0]
        x, y, z = cup.pose.position
        moved = msgspec.structs.replace(cup.pose, position=(x, y, math.nextafter(z, 1.0)))
        objects = (msgspec.structs.replace(cup, pose=moved), *truth.objects[1:])
        return msgspec.json.encode(msgspec.structs.replace(truth, objects=objects))

    result = resim_recording(rewritten(tmp_path, "sim/truth", nudged))
    difference = result.difference
    assert difference is not None and difference.step == 1000
    assert difference.what == "cup1 position"
    assert difference.recorded != difference.resimulated
    assert str(difference).startswith("step 1000: cup1 position: recorded (")


def test_a_recording_without_a_scene_says_what_is_missing(tmp_path: Path) -> None:
    messages, metadata = messages_of(FIXTURE)
    del metadata["refplan.input.scene"]
    bare = write_recording(tmp_path / "bare.mcap", messages, metadata)
    done = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", str(bare), "--resim"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert "does not say which scene the run used" in done.stderr
    assert "--scene FILE" in done.stderr
