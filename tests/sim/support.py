"""Shared helpers of the simulation tests: build the fetch-cup world, run a skill to its end."""

from __future__ import annotations

from pathlib import Path

from schemas.skills import SkillCall, SkillStatus
from services.sim.engine import Output, Simulation, SkillUpdate
from services.sim.world import build_world
from services.world.scene import load_scene

REPO = Path(__file__).resolve().parents[2]
FETCH_CUP = REPO / "domains/household/scenes/fetch-cup.toml"
ROBOT = "omnirob"
MAX_SKILL_STEPS = 4000  # 40 s of sim time: every fetch-cup skill ends well before


def fetch_cup() -> Simulation:
    return Simulation(build_world(load_scene(FETCH_CUP)))


def run_skill(sim: Simulation, action: str, *args: str) -> tuple[SkillUpdate, list[Output]]:
    """Call a skill and step until it ends (a condition, bounded in sim steps)."""
    skill_id = f"{action}-{sim.step}"
    sim.call(SkillCall(skill_id=skill_id, action=action, args=(ROBOT, *args)))
    outputs = sim.started()
    for _ in range(MAX_SKILL_STEPS):
        outputs += sim.advance()
        ended = [
            o
            for o in outputs
            if isinstance(o, SkillUpdate)
            and o.skill_id == skill_id
            and o.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED)
        ]
        if ended:
            return ended[0], outputs
    raise AssertionError(f"{action} {args} did not end within {MAX_SKILL_STEPS} steps")
