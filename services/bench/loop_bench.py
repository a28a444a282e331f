"""`refplan bench loop`: the paper's experiment, run after run, disturbed at varied moments.

Each run is one `refplan run` of an experiment scenario (a fresh `refplan up` of the
SAPIEN stack at `--rate max`: the simulation has no reset, and the kb's and executor's
journals belong to one run, so each run starts SAPIEN again). Run i disturbs at moment
i mod 4, each moment a shipped scenario of domains/household/experiments/:
  approach    fetch-cup-approach: the cup is moved as the robot starts to drive to it
  grasp       fetch-cup (the paper's): the cup is moved as the grasp starts
  carry       fetch-two-cups-carry: the second cup is moved while the robot carries the first
  after-drop  fetch-two-cups-after-drop: the second cup is moved right after the first is set down
and every cup starts at a spot of its shelf drawn from --seed (x within -5..+2 cm, y
within +-15 cm of the scene's spot).

Every figure is read from the runs' recordings (`experiment_figures`):
  runs, reached, not_started (the stack did not start: counted as not reached);
  actions_scheduled, actions_succeeded, replans (sums over the runs);
  sim_s_median, wall_s_median: the goal, submission to its end;
  replan_latency_sim_s_median: disturbance applied -> the new plan's first step dispatched
    (sim time); decision_latency_wall_s_median, _p95: the first camera frame showing the
    change -> that dispatch (publish times, wall);
  perception_error_p95_mm: every object perception reported against `sim/truth`, all runs;
  run_wall_s_median, run_wall_s_max: refplan up started to stopped (measured by the bench);
and one row per run (moment, spots, outcome, reason, figures, recording).
"""

from __future__ import annotations

import random
import statistics
from collections.abc import Callable
from pathlib import Path
from typing import Any

from services.bench.errors import BenchError
from services.bench.experiment import (
    ExperimentRun,
    ScenarioRefused,
    outcome_fields,
    run_experiment,
    stack_files,
)
from services.bench.scene_variants import placed
from services.bench.stats import percentile
from services.runtime.config import ConfigError
from services.scenarios.experiment import load_scenario
from services.world.scene import load_scene

EXPERIMENTS = Path(__file__).resolve().parents[2] / "domains/household/experiments"
MOMENTS: tuple[tuple[str, Path], ...] = (
    ("approach", EXPERIMENTS / "fetch-cup-approach.toml"),
    ("grasp", EXPERIMENTS / "fetch-cup.toml"),
    ("carry", EXPERIMENTS / "fetch-two-cups-carry.toml"),
    ("after-drop", EXPERIMENTS / "fetch-two-cups-after-drop.toml"),
)
SPREAD_X_M = (-0.05, 0.02)  # towards the wall / towards the room
SPREAD_Y_M = (-0.15, 0.15)


def spots_for(scene_path: Path, rng: random.Random) -> dict[str, tuple[float, float]]:
    """A spot near each object's own, on the same furniture, drawn from `rng`."""
    spots = {}
    for obj in load_scene(scene_path).spec.objects:
        x, y = obj.at_m
        spots[obj.name] = (
            round(x + rng.uniform(*SPREAD_X_M), 3),
            round(y + rng.uniform(*SPREAD_Y_M), 3),
        )
    return spots


def run(
    runs: int,
    seed: int,
    folder: Path,
    rate: str = "max",
    progress: Callable[[str], None] = lambda _line: None,
) -> dict[str, Any]:
    rng = random.Random(seed)
    folder.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    results: list[ExperimentRun] = []
    for index in range(runs):
        moment, scenario_path = MOMENTS[index % len(MOMENTS)]
        try:
            scenario = load_scenario(scenario_path)
            spots = spots_for(scenario.scene, rng)
            scene = folder / f"run{index}-{scenario.scene.name}"
            placed(scenario.scene, spots, scene)
            files = stack_files(scenario, scene=scene, rate=rate)
        except ConfigError as error:
            raise BenchError(str(error)) from None
        progress(f"run {index + 1}/{runs}: {moment} ({scenario.name}), spots {spots}")
        try:
            result = run_experiment(
                scenario,
                folder / "recordings",
                files=files,
                goal_id=f"loop{index}",
                progress=progress,
            )
        except ScenarioRefused:
            raise  # the scenario is wrong: every run would be
        except BenchError as error:
            # A stack that did not start is a run that did not reach the goal.
            progress(f"run {index + 1}/{runs}: not started: {error}")
            rows.append({"moment": moment, "spots": spots, "outcome": "not started",
                         "reason": str(error).splitlines()[0]})  # fmt: skip
            continue
        results.append(result)
        fields = outcome_fields(result)
        rows.append({"moment": moment, "spots": spots, **fields})
        progress(
            f"run {index + 1}/{runs}: {fields['outcome']}, {fields['actions_scheduled']} actions, "
            f"{fields['replans']} replans, {fields['run_wall_s']} s wall"
        )
    return summary(results, rows, seed, runs)


def summary(
    results: list[ExperimentRun], rows: list[dict[str, Any]], seed: int, runs: int
) -> dict[str, Any]:
    """The figures over the runs that started (`runs` counts all, `not_started` those
    whose stack did not start)."""
    figures = [r.figures for r in results]
    disturbances = [d for f in figures for d in f.disturbances]
    replan = [d.replan_latency_sim_s for d in disturbances if d.replan_latency_sim_s is not None]
    decision = [
        d.decision_latency_wall_s for d in disturbances if d.decision_latency_wall_s is not None
    ]
    errors = [e for f in figures for e in f.perception_errors_mm]

    def median(values: list[float | None]) -> float | None:
        known = [v for v in values if v is not None]
        return round(statistics.median(known), 3) if known else None

    def p95(values: list[float]) -> float | None:
        found = percentile(values, 95)
        return None if found is None else round(found, 3)

    return {
        "seed": seed,
        "runs": runs,
        "reached": sum(f.outcome == "reached" for f in figures),
        "not_started": runs - len(results),
        "actions_scheduled": sum(f.actions_scheduled for f in figures),
        "actions_succeeded": sum(f.actions_succeeded for f in figures),
        "replans": sum(f.replans for f in figures),
        "sim_s_median": median([f.sim_s for f in figures]),
        "wall_s_median": median([f.wall_s for f in figures]),
        "replan_latency_sim_s_median": median(list(replan)),
        "decision_latency_wall_s_median": median(list(decision)),
        "decision_latency_wall_s_p95": p95(decision),
        "disturbances_applied": len(disturbances),
        "disturbances_replanned": len(replan),
        "perception_detections": len(errors),
        "perception_error_p95_mm": p95(errors),
        "run_wall_s_median": median([r.run_wall_s for r in results]),
        "run_wall_s_max": round(max(r.run_wall_s for r in results), 3) if results else None,
        "rows": rows,
    }
