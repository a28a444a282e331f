"""The arm's continuous joints (the three rolls) past a full turn: PhysX keeps their
positions in [-2 pi, 2 pi) and jumps them by 4 pi beyond, while a drive target stays
put. A roll driven past 2 pi used to spin back and forth and miss by almost a turn
("the arm did not reach above dining-table (joint error 5.958 rad)" in the experiment
loop, after the second cup's place); the arm must reach and hold such goals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from services.sim.fetch import ARM_JOINTS
from services.sim.skills import Controller, move_arm
from services.sim.world import SimWorld, build_world
from services.world.scene import load_scene
from tests.sim.support import FETCH_CUP

pytestmark = pytest.mark.integration
MAX_STEPS = 2000
ROLLS = ("upperarm_roll_joint", "forearm_roll_joint", "wrist_roll_joint")


@pytest.fixture(scope="module")
def world() -> SimWorld:
    return build_world(load_scene(FETCH_CUP))


def run_move(world: SimWorld, goal: np.ndarray) -> str:
    controller = Controller([lambda: move_arm(world, goal, "the goal")])
    for _ in range(MAX_STEPS):
        outcome = controller.step()
        if outcome is not None:
            return outcome
        world.advance()
    raise AssertionError(f"the arm's move did not end within {MAX_STEPS} steps")


@pytest.mark.parametrize("roll", ROLLS)
def test_a_roll_reaches_and_holds_a_goal_past_a_full_turn(world: SimWorld, roll: str) -> None:
    robot = world.robot
    index = ARM_JOINTS.index(roll)
    start = robot.arm()
    near, past = start.copy(), start.copy()
    near[index] = 2 * math.pi - 0.4
    past[index] = 2 * math.pi + 0.5  # crosses PhysX's wrap at 2 pi
    assert run_move(world, near) == ""
    assert run_move(world, past) == ""
    for _ in range(100):  # and it stays there
        world.advance()
    assert robot.arm()[index] == pytest.approx(past[index], abs=0.02)
    # The same physical pose as the turn PhysX reports: nothing spun.
    raw = robot.qpos()[robot.arm_index][index]
    assert math.remainder(raw - past[index], 2 * math.pi) == pytest.approx(0.0, abs=0.02)
    back = past.copy()
    back[index] = -2 * math.pi - 0.5  # and past the wrap at -2 pi, two turns back
    assert run_move(world, back) == ""
    assert robot.arm()[index] == pytest.approx(back[index], abs=0.02)
    assert run_move(world, start) == ""
