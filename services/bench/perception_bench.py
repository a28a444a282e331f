"""`refplan bench perception`: camera perception against the simulation's ground truth.

In-process (renderer, engine and the perception estimator, without the bus): the
fetch-cup world is built from the scene file, both cameras render at their rate of sim
time, and the fetch task runs without disturbance (approach, grasp, move, approach,
drop), then 5 s of sim time with the cup on the table. Every frame goes through perception as the service runs it (JPEG decode, AprilTag
detection, pose, resting prior); each object it reports is compared with `sim/truth` at
the frame's step. Figures:
- frames, detections: frames estimated, objects reported over them;
- detection_ms: p50 wall time per frame (decode + detection + estimation);
- perception_error_p50_mm / p95 / max: distance of the reported to the true position;
- sigma_coverage_p95: p95 of error / position_sigma_m (about 2 for a fitting 1-sigma);
- detections_resting, detections_free: reports on a surface and off every surface (the
  cup in the gripper), with the p95 error of each.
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
AFTER_S = 5.0  # sim time after the drop: the cup on the table in the kitchen camera
RESTING_SIGMA_M = 0.005  # below: a resting-prior report (free ones are centimetres)


def run(progress: Callable[[str], None] = print) -> dict[str, object]:
    import numpy as np

    from schemas.skills import SkillCall, SkillStatus
    from services.perception.catalogue import Catalogue
    from services.perception.estimator import Estimator
    from services.perception.markers import decode_grey
    from services.sim.camera import CameraRig
    from services.sim.engine import Simulation, SkillUpdate
    from services.sim.truth import truth
    from services.sim.world import build_world
    from services.world.scene import load_scene

    world = build_world(load_scene(SCENE))
    rig = CameraRig(world)
    rig.render_now()
    estimator = Estimator(Catalogue.of(world.scene))
    sim = Simulation(world)
    robot = world.scene.spec.robot.name
    detection_ms: list[float] = []
    errors_mm: list[float] = []
    coverage: list[float] = []
    resting_mm: list[float] = []
    free_mm: list[float] = []
    frames = 0

    def look() -> None:
        nonlocal frames
        if not rig.due(world.step):
            return
        true = {o.name: np.asarray(o.pose.position) for o in truth(world).objects}
        for frame in rig.render():
            start = time.perf_counter()
            grey = decode_grey(frame.jpeg)
            if grey is None:
                raise BenchError(f"a rendered frame does not decode (step {frame.step})")
            estimate = estimator.frame(frame.camera, grey, frame.info)
            detection_ms.append((time.perf_counter() - start) * 1e3)
            frames += 1
            for seen in estimate.objects:
                error = float(np.linalg.norm(np.asarray(seen.pose.position) - true[seen.object]))
                errors_mm.append(error * 1e3)
                coverage.append(error / seen.position_sigma_m)
                kind = resting_mm if seen.position_sigma_m < RESTING_SIGMA_M else free_mm
                kind.append(error * 1e3)

    for action, args in FETCH:
        skill_id = f"{action}-{world.step}"
        sim.call(SkillCall(skill_id=skill_id, action=action, args=(robot, *args)))
        sim.started()
        for _ in range(MAX_SKILL_STEPS):
            outputs = sim.advance()
            look()
            ended = [o for o in outputs if isinstance(o, SkillUpdate) and o.skill_id == skill_id]
            if any(o.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED) for o in ended):
                progress(f"{action}: {ended[-1].status.value}, {frames} frames so far")
                break
        else:
            raise BenchError(f"{action} did not end within {MAX_SKILL_STEPS} steps")
    for _ in range(round(AFTER_S / world.dt_s)):
        sim.advance()
        look()
    progress(f"after the drop: {frames} frames")

    def p(values: list[float], q: float, digits: int = 2) -> float | None:
        found = percentile(values, q)
        return None if found is None else round(found, digits)

    return {
        "scene": SCENE.name,
        "frames": frames,
        "detections": len(errors_mm),
        "detection_ms": p(detection_ms, 50, 1),
        "perception_error_p50_mm": p(errors_mm, 50),
        "perception_error_p95_mm": p(errors_mm, 95),
        "perception_error_max_mm": round(max(errors_mm), 2) if errors_mm else None,
        "sigma_coverage_p95": p(coverage, 95),
        "detections_resting": len(resting_mm),
        "resting_error_p95_mm": p(resting_mm, 95),
        "detections_free": len(free_mm),
        "free_error_p95_mm": p(free_mm, 95),
    }
