"""The fetch task on the physical robot, without disturbance: drive, grasp, carry, put."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.skills import SkillStatus
from services.sim.engine import Simulation
from services.sim.skills import DOCK_TOLERANCE_M
from services.world.robot import SkillRefused
from tests.sim.support import fetch_cup, run_skill

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return fetch_cup()


def test_the_cup_reaches_the_dining_table(sim: Simulation) -> None:
    steps = [
        ("approach", "shelf-left", "pantry"),
        ("grasp", "cup1", "shelf-left"),
        ("move", "kitchen", "pantry"),
        ("approach", "dining-table", "kitchen"),
        ("drop", "cup1", "dining-table"),
    ]
    for action, *args in steps:
        outcome, _ = run_skill(sim, action, *args)
        assert outcome.status is SkillStatus.SUCCEEDED, (action, args, outcome.reason)
        if action == "approach":
            dock = sim.world.scene.furniture(args[0]).dock
            x, y, _ = sim.world.robot.base()
            assert np.hypot(x - dock.x_m, y - dock.y_m) <= DOCK_TOLERANCE_M
    assert sim.base_of("cup1") == "dining-table"
    cup = sim.world.object_pose("cup1")
    assert cup is not None
    # It stands upright on the table top (0.72 m) under gravity: centre at half its height.
    assert cup.p[2] == pytest.approx(0.72 + 0.06, abs=0.005)
    body = sim.world.body("cup1")
    assert np.linalg.norm(body.get_linear_velocity()) < 0.005


def test_a_grasp_where_the_cup_is_not_fails_with_the_reason(sim: Simulation) -> None:
    outcome, _ = run_skill(sim, "grasp", "cup1", "shelf-left")
    assert outcome.status is SkillStatus.FAILED
    assert outcome.reason == "cup1 is not on shelf-left"


@pytest.mark.parametrize(
    ("action", "args", "expected"),
    [
        ("give", ("cup1", "me"), "no skill for give: the scene models no humans"),
        ("approach", ("me", "kitchen"), "approach: the robot has no docking pose at 'me'"),
        ("fly", ("kitchen",), "no skill for action 'fly'"),
    ],
)
def test_what_the_robot_cannot_do_is_refused(
    sim: Simulation, action: str, args: tuple[str, ...], expected: str
) -> None:
    from schemas.skills import SkillCall

    with pytest.raises(SkillRefused, match=expected):
        sim.call(SkillCall(skill_id="x", action=action, args=("omnirob", *args)))
