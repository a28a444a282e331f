"""`refplan bench sim`: the SAPIEN simulation's speed on the fetch-cup scene.

In-process (the engine and the renderer, without the bus): the world is built from
the scene file, one camera renders at its rate of sim time (default the pantry camera at
2 Hz), and the fetch task runs without disturbance as fast as the machine allows
(`--rate max`). Figures:
- startup_s: import of SAPIEN, world build, camera set-up and the first frame (the
  first frame compiles lavapipe's shaders);
- physics_step_ms: p50 wall time of one step (skill controller + physics);
- render_ms: p50 wall time of rendering and JPEG-encoding one frame;
- real_time_factor: sim seconds per wall second over the fetch run, frames included;
- fetch_run_wall_s: wall time of the fetch run (approach, grasp, move, approach, drop).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from services.bench.errors import BenchError
from services.bench.stats import percentile

SCENE = Path(__file__).resolve().parents[2] / "domains/household/scenes/fetch-cup.toml"
FETCH = [
    ("approach", ("shelf-left", "pantry")),
    ("grasp", ("cup1", "shelf-left")),
    ("move", ("kitchen", "pantry")),
    ("approach", ("dining-table", "kitchen")),
    ("drop", ("cup1", "dining-table")),
]
MAX_SKILL_STEPS = 6000


def run(camera: str = "pantry", progress: Callable[[str], None] = print) -> dict[str, object]:
    start = time.perf_counter()
    from schemas.skills import SkillCall, SkillStatus
    from services.sim.camera import CameraRig
    from services.sim.engine import Simulation, SkillUpdate
    from services.sim.world import build_world
    from services.world.scene import load_scene

    world = build_world(load_scene(SCENE))
    try:
        rig = CameraRig(world, [camera])
    except ValueError as error:
        raise BenchError(str(error)) from None
    rig.render_now()
    startup_s = time.perf_counter() - start
    progress(f"first frame after {startup_s:.1f} s")
    sim = Simulation(world)
    robot = world.scene.spec.robot.name
    step_ms: list[float] = []
    render_ms: list[float] = []
    outcomes: list[str] = []
    run_start = time.perf_counter()
    first_step = world.step
    for action, args in FETCH:
        skill_id = f"{action}-{world.step}"
        sim.call(SkillCall(skill_id=skill_id, action=action, args=(robot, *args)))
        sim.started()
        for _ in range(MAX_SKILL_STEPS):
            t = time.perf_counter()
            outputs = sim.advance()
            step_ms.append((time.perf_counter() - t) * 1e3)
            if rig.due(world.step):
                render_ms += [f.render_s * 1e3 for f in rig.render()]
            ended = [o for o in outputs if isinstance(o, SkillUpdate) and o.skill_id == skill_id]
            if any(o.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED) for o in ended):
                outcome = ended[-1]
                outcomes.append(f"{action}: {outcome.status.value} {outcome.reason}".strip())
                break
        else:
            raise BenchError(f"{action} did not end within {MAX_SKILL_STEPS} steps")
        progress(outcomes[-1])
    wall_s = time.perf_counter() - run_start
    sim_s = (world.step - first_step) * world.dt_s
    return {
        "camera": camera,
        "startup_s": round(startup_s, 2),
        "physics_step_ms": round(percentile(step_ms, 50) or 0.0, 3),
        "render_ms": round(percentile(render_ms, 50) or 0.0, 1),
        "frames": len(render_ms),
        "real_time_factor": round(sim_s / wall_s, 2),
        "fetch_run_sim_s": round(sim_s, 2),
        "fetch_run_wall_s": round(wall_s, 2),
        "fetch_succeeded": all(": succeeded" in o for o in outcomes),
        "outcomes": outcomes,
    }
