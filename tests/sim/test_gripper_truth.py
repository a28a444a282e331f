"""After a failed skill the robot tells the kb what its gripper holds: a drop that failed
with the object out of the gripper empties the arm (so the same drop is not retried on a
cup the robot no longer has), a grasp that failed with the object in it fills the arm."""

from __future__ import annotations

import pytest

from schemas.skills import SkillCall, SkillStatus
from services.pddl import Fact
from services.sim.robot import SimRobot
from services.world.robot import SkillUpdate
from tests.sim.support import MAX_SKILL_STEPS, ROBOT, fetch_cup

pytestmark = pytest.mark.integration
HELD = Fact("position", ("cup1", ROBOT))
ON_SHELF = Fact("position", ("cup1", "shelf-left"))
EMPTY = Fact("arm-empty", (ROBOT,))


@pytest.fixture(scope="module")
def robot() -> SimRobot:
    return SimRobot(fetch_cup())


def run(robot: SimRobot, action: str, *args: str) -> SkillUpdate:
    """Call a skill, step until it ends; a success's effects become the robot's state
    (as the kb's answer would make them)."""
    skill_id = f"{action}-{robot.step}"
    robot.call(SkillCall(skill_id=skill_id, action=action, args=(ROBOT, *args)))
    outputs = robot.started()
    for _ in range(MAX_SKILL_STEPS):
        outputs += robot.advance()
        for output in outputs:
            if (
                isinstance(output, SkillUpdate)
                and output.skill_id == skill_id
                and output.status is not SkillStatus.STARTED
            ):
                if output.status is SkillStatus.SUCCEEDED:
                    robot.world_changed(robot.state.apply(output.add, output.remove))
                return output
    raise AssertionError(f"{action} {args} did not end within {MAX_SKILL_STEPS} steps")


def test_a_failed_drop_of_a_cup_not_in_the_gripper_empties_the_arm(robot: SimRobot) -> None:
    run(robot, "approach", "shelf-left", "pantry")
    # The kb has the cup in the gripper (as after a drop that let go, then failed).
    robot.world_changed(robot.state.apply({HELD}, {ON_SHELF, EMPTY}))
    failed = run(robot, "drop", "cup1", "shelf-left")
    assert failed.status is SkillStatus.FAILED
    assert failed.reason == "omnirob does not hold cup1"
    assert failed.add == {ON_SHELF, EMPTY} and failed.remove == frozenset()
    robot.seen_by = "camera"  # where the cup is, is then the cameras' to say
    failed = run(robot, "drop", "cup1", "shelf-left")
    assert failed.add == {Fact("position", ("cup1", "nowhere")), EMPTY}
    robot.seen_by = "report"
    robot.world_changed(robot.state.apply({ON_SHELF, EMPTY}, {HELD}))


def test_a_failed_grasp_with_the_cup_in_the_gripper_fills_the_arm(robot: SimRobot) -> None:
    grasped = run(robot, "grasp", "cup1", "shelf-left")
    assert grasped.status is SkillStatus.SUCCEEDED, grasped.reason
    # The kb has the arm empty (it missed the grasp's effects): the grasp is tried again.
    robot.world_changed(robot.state.apply({ON_SHELF, EMPTY}, {HELD}))
    failed = run(robot, "grasp", "cup1", "shelf-left")
    assert failed.status is SkillStatus.FAILED
    assert failed.reason == "the gripper already holds cup1"
    assert failed.add == {HELD} and failed.remove == {EMPTY}


def test_a_failed_skill_that_agrees_with_the_gripper_reports_nothing(robot: SimRobot) -> None:
    robot.world_changed(robot.state.apply({HELD}, {ON_SHELF, EMPTY}))  # as it is
    failed = run(robot, "grasp", "cup1", "shelf-left")
    assert failed.status is SkillStatus.FAILED
    assert failed.add == frozenset() and failed.remove == frozenset()
