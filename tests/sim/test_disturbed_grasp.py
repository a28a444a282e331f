"""The paper's disturbance on the physical robot: as the grasp starts, a person moves the
cup to the other shelf; the grasp fails for the physical reason; grasping it there works."""

from __future__ import annotations

import tomllib

import msgspec
import pytest

from schemas.disturb import Disturbance
from schemas.skills import SkillStatus
from services.sim.engine import Simulation, WorldChange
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
    assert [(i.step, type(i.message).__name__) for i in sim.inputs] == [
        (1, "Disturbance"),
        (1, "SkillCall"),
        (sim.inputs[2].step, "SkillCall"),
    ]


def test_the_cup_is_grasped_on_the_other_shelf(sim: Simulation) -> None:
    outcome, _ = run_skill(sim, "approach", "shelf-right", "pantry")
    assert outcome.status is SkillStatus.SUCCEEDED, outcome.reason
    outcome, _ = run_skill(sim, "grasp", "cup1", "shelf-right")
    assert outcome.status is SkillStatus.SUCCEEDED, outcome.reason
    assert sim.hand.grip is not None and sim.hand.grip.name == "cup1"
