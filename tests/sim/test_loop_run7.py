"""Run 7 of `refplan bench loop --runs 10 --seed 0` (the carry moment), re-simulated from
its journal: the cups at that run's spots, each skill called at the step the robot took
it. The second cup's place used to fail after letting go ("the arm did not reach above
dining-table (joint error 5.958 rad)": the wrist roll, at -4.9 rad after the carry,
was driven to -7.5 rad, past PhysX's wrap at -2 pi, and stuck at -4.5); every skill must
succeed and both cups end on the dining table."""

from __future__ import annotations

import tomllib
from pathlib import Path

import msgspec
import pytest

from schemas.disturb import Disturbance
from schemas.skills import SkillCall, SkillStatus
from services.bench.scene_variants import placed
from services.sim.engine import Simulation, SkillUpdate
from services.sim.world import build_world
from tests.sim.support import MAX_SKILL_STEPS, REPO, ROBOT

pytestmark = pytest.mark.integration
SCENE = REPO / "domains/household/scenes/fetch-two-cups.toml"
DISTURBANCES = REPO / "domains/household/experiments/disturbances/carry.toml"
SPOTS = {"cup1": (-2.986, -0.555), "cup2": (-2.993, 0.821)}  # the run's, drawn from seed 0
CALLS = [  # (step the robot took the call at, action, arguments after the robot)
    (300, "approach", ("shelf-left", "pantry")),
    (642, "grasp", ("cup1", "shelf-left")),
    (1550, "move", ("kitchen", "pantry")),
    (2450, "approach", ("dining-table", "kitchen")),
    (2637, "drop", ("cup1", "dining-table")),
    (3687, "move", ("pantry", "kitchen")),
    (4424, "approach", ("shelf-left", "pantry")),
    (4900, "grasp", ("cup2", "shelf-left")),
    (5800, "move", ("kitchen", "pantry")),
    (6600, "approach", ("dining-table", "kitchen")),
    (6800, "drop", ("cup2", "dining-table")),
]


def test_run_7_of_the_loop_delivers_both_cups(tmp_path: Path) -> None:
    sim = Simulation(build_world(placed(SCENE, SPOTS, tmp_path / "scene.toml")))
    for raw in tomllib.loads(DISTURBANCES.read_text())["disturbances"]:
        sim.disturb(msgspec.convert(raw, Disturbance))
    for number, (step, action, args) in enumerate(CALLS, start=1):
        while sim.step < step:
            sim.advance()
        skill_id = f"loop6/{number}"
        sim.call(SkillCall(skill_id=skill_id, action=action, args=(ROBOT, *args)))
        sim.started()  # fires the disturbance on the first move's start
        ended: list[SkillUpdate] = []
        for _ in range(MAX_SKILL_STEPS):
            ended = [
                o
                for o in sim.advance()
                if isinstance(o, SkillUpdate)
                and o.skill_id == skill_id
                and o.status is not SkillStatus.STARTED
            ]
            if ended:
                break
        assert ended, f"{action} {args} did not end within {MAX_SKILL_STEPS} steps"
        assert ended[0].status is SkillStatus.SUCCEEDED, (step, action, args, ended[0].reason)
    assert sim.base_of("cup1") == sim.base_of("cup2") == "dining-table"
