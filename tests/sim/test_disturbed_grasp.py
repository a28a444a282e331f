"""The paper's disturbance on the physical robot: as the grasp starts, a person moves the
cup to the other shelf; the grasp fails for the physical reason; grasping it there works,
and the cup is carried to the dining table and put down there."""

from __future__ import annotations

import tomllib

import msgspec
import numpy as np
import pytest

from schemas.disturb import Disturbance, MoveObject
from schemas.skills import SkillStatus
from services.pddl import Fact
from services.sim.engine import Simulation, WorldChange
from services.sim.robot import SimRobot
from services.world.robot import Output
from services.world.robot import WorldChange as RobotChange
from tests.sim.support import REPO, fetch_cup, run_skill

pytestmark = pytest.mark.integration
SCRIPT = REPO / "domains/household/problems/fetch-cup.disturbances.toml"


@pytest.fixture(scope="module")
def sim() -> Simulation:
    sim = fetch_cup()
    for raw in tomllib.loads(SCRIPT.read_text())["disturbances"]:
        sim.disturb(msgspec.convert(raw, Disturbance))
    return sim


def test_the_grasp_fails_because_the_cup_is_gone(sim: Simulation) -> None:
    outcome, _ = run_skill(sim, "approach", "shelf-left", "pantry")
    assert outcome.status is SkillStatus.SUCCEEDED
    outcome, outputs = run_skill(sim, "grasp", "cup1", "shelf-left")
    assert WorldChange("person-moves-cup", "cup1", "shelf-right") in outputs
    assert outcome.status is SkillStatus.FAILED
    assert outcome.reason.startswith("no object within 3 cm of the gripper (cup1 is 1.")
    assert sim.base_of("cup1") == "shelf-right"
    # Every input is recorded with the step it was accepted at (the script's before the
    # first skill, at step 1: building the world takes one step).
    taken = [
        (i.seq, i.step, i.call and i.call.action, i.disturbance is not None) for i in sim.inputs
    ]
    assert taken == [
        (0, 1, None, True),
        (1, 1, "approach", False),
        (2, sim.inputs[2].step, "grasp", False),
    ]


def test_the_cup_is_grasped_on_the_other_shelf(sim: Simulation) -> None:
    outcome, _ = run_skill(sim, "approach", "shelf-right", "pantry")
    assert outcome.status is SkillStatus.SUCCEEDED, outcome.reason
    outcome, _ = run_skill(sim, "grasp", "cup1", "shelf-right")
    assert outcome.status is SkillStatus.SUCCEEDED, outcome.reason
    assert sim.hand.grip is not None and sim.hand.grip.name == "cup1"


def test_the_cup_from_the_other_shelf_reaches_the_dining_table(sim: Simulation) -> None:
    """The replan's tail. Docked at the right shelf the base's yaw is a hair above pi, so
    the turn towards the kitchen ends a hair above 2 pi, where PhysX wraps the yaw joint's
    position by 4 pi: the base must keep its heading through that (before the fix it spun
    a full turn during the drop and the arm missed the table)."""
    for action, *args in [
        ("move", "kitchen", "pantry"),
        ("approach", "dining-table", "kitchen"),
        ("drop", "cup1", "dining-table"),
    ]:
        outcome, _ = run_skill(sim, action, *args)
        assert outcome.status is SkillStatus.SUCCEEDED, (action, args, outcome.reason)
    dock = sim.world.scene.furniture("dining-table").dock
    _, _, yaw = sim.world.robot.base()
    assert abs(np.angle(np.exp(1j * (yaw - dock.yaw_rad)))) < 0.05
    assert sim.base_of("cup1") == "dining-table"
    cup = sim.world.object_pose("cup1")
    assert cup is not None and cup.p[2] == pytest.approx(0.72 + 0.06, abs=0.005)


def test_with_cameras_the_robot_reports_only_what_its_gripper_feels() -> None:
    """`--disturbances-seen-by camera`: a move of the cup gives the kb no facts (the
    cameras will); a person taking it out of the gripper empties the arm and leaves the cup
    `nowhere` until a camera places it. `report` sends the placement at once."""

    def move(robot: SimRobot, to: str) -> list[Output]:
        change = MoveObject(object="cup1", to=to)
        robot.disturb(Disturbance(disturbance_id=f"to-{to}", change=change))
        return robot.advance()

    def cup_at(base: str) -> Fact:
        return Fact("position", ("cup1", base))

    camera = SimRobot(fetch_cup(), seen_by="camera")
    assert move(camera, "shelf-right") == [RobotChange("to-shelf-right", frozenset())]
    held = camera.state.apply(
        {cup_at("omnirob")}, {cup_at("shelf-left"), Fact("arm-empty", ("omnirob",))}
    )
    camera.world_changed(held)
    assert move(camera, "shelf-left") == [
        RobotChange(
            "to-shelf-left", frozenset({cup_at("nowhere"), Fact("arm-empty", ("omnirob",))})
        )
    ]
    report = SimRobot(fetch_cup())
    assert move(report, "shelf-right") == [
        RobotChange("to-shelf-right", frozenset({cup_at("shelf-right")}))
    ]
