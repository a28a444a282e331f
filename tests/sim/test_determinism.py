"""Same scene built in the same order + same inputs at the same steps = bit-identical poses;
a different input gives different poses (so the comparison can fail)."""

from __future__ import annotations

import msgspec
import pytest

from schemas.camera import Pose
from schemas.disturb import AtStep, Disturbance, MoveObject
from services.sim.engine import Simulation
from services.sim.truth import truth
from tests.sim.support import fetch_cup, run_skill

pytestmark = pytest.mark.integration


def scripted_run(x_m: float) -> tuple[Simulation, list[bytes]]:
    """Approach, a person putting the cup down at (x_m, 0.7) on the right shelf at step
    400, a failing grasp: the ground truth after each skill."""
    sim = fetch_cup()
    pose = Pose(position=(x_m, 0.7, 0.761))  # 1 mm above the shelf top: it drops
    sim.disturb(
        Disturbance(
            disturbance_id="d",
            change=MoveObject(object="cup1", pose=pose),
            when=AtStep(step=400),
        )
    )
    frames: list[bytes] = []
    for action, *args in [("approach", "shelf-left", "pantry"), ("grasp", "cup1", "shelf-left")]:
        run_skill(sim, action, *args)
        frames.append(msgspec.json.encode(truth(sim.world)))
    return sim, frames


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[Simulation, list[bytes]]]:
    # The simulations are kept alive: an articulation dies with its scene.
    return {"a": scripted_run(-3.0), "b": scripted_run(-3.0), "c": scripted_run(-3.001)}


def test_same_inputs_give_bit_identical_poses(
    runs: dict[str, tuple[Simulation, list[bytes]]],
) -> None:
    (sim_a, truth_a), (sim_b, truth_b) = runs["a"], runs["b"]
    assert sim_a.step == sim_b.step
    assert truth_a == truth_b  # JSON of float64 poses: equal text = equal bits
    assert sim_a.world.robot.qpos().tobytes() == sim_b.world.robot.qpos().tobytes()


def test_another_input_step_gives_other_poses(
    runs: dict[str, tuple[Simulation, list[bytes]]],
) -> None:
    assert runs["a"][1] != runs["c"][1]
