"""`refplan disturb` on the SAPIEN stack, as a user would use it (the stack without its
scripted disturbance): the person moves the cup as the first grasp starts, the grasp fails
for the physical reason, the executor replans and the robot delivers the cup; then the
person takes the cup away and puts it back on a shelf, which the simulation does and the
kb follows (the symbolic robot refuses a removal: tests/cli/test_disturb.py). No camera
renders here, so the simulation reports the changes (`--disturbances-seen-by report`);
the cameras' side is tests/sim/test_camera_loop.py."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import pytest

from services.supervisor.stack import load_stack
from tests.support.sim_stack import sim_stack
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

GOAL = "(= (position cup1) dining-table)"
CUP_POSITION = ("state", "--predicate", "position", "--arg", "cup1")


@pytest.fixture(scope="module")
def up(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Up]:
    tmp_path = tmp_path_factory.mktemp("sim-disturb")
    # No camera renders, so the simulation reports what the person did itself.
    stack = sim_stack(tmp_path, cameras="none", scripted=False, seen_by="report")
    up = Up(tmp_path, stack, services=len(load_stack(stack).services))
    try:
        wait_for(up.all_ready, 120, "the stack's services ready")
        yield up
        up.process.send_signal(signal.SIGTERM)
        up.process.wait(30)
    except BaseException:
        print(up.output())
        raise
    finally:
        up.close()


def cup_facts(up: Up) -> list[str]:
    return [line for line in up.cli(*CUP_POSITION).stdout.splitlines() if "(position" in line]


def test_the_cup_moved_as_the_grasp_starts_is_delivered_after_a_replan(up: Up) -> None:
    armed = up.cli("disturb", "move", "cup1", "shelf-right", "--on", "grasp:started", "--id", "p1")
    assert armed.returncode == 0, armed.stderr
    assert armed.stdout == "p1 accepted: move cup1 to shelf-right, when a grasp skill is started\n"
    goal = up.cli("goal", GOAL, timeout_s=240)
    out = goal.stdout
    assert goal.returncode == 0, out + goal.stderr + up.output()
    assert "no object within 3 cm of the gripper" in out
    assert "replanning" in out and "(grasp omnirob cup1 shelf-right)" in out
    assert cup_facts(up) == ["(= (position cup1) dining-table)"]


def test_the_simulation_takes_the_cup_away_and_puts_it_back(up: Up) -> None:
    removed = up.cli("disturb", "remove", "cup1")
    assert removed.returncode == 0, removed.stderr
    wait_for(lambda: cup_facts(up) == ["(= (position cup1) nowhere)"], 20, "cup1 lost to the robot")
    added = up.cli("disturb", "add", "cup1", "shelf-left")
    assert added.returncode == 0, added.stderr
    wait_for(lambda: cup_facts(up) == ["(= (position cup1) shelf-left)"], 20, "cup1 on shelf-left")
