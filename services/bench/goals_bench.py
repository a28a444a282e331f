"""`refplan bench goals`: goal-menu timings per world size, against Fast Downward.

For every size, in this order and each in a fresh child process:

1. :mod:`services.bench.goals_child` measures reachability, the root menu and random
   refinement walks on ``household.generate(size, seed)`` and its own peak RSS;
2. :mod:`services.bench.fd_baseline` lets Fast Downward's translator ground the same
   world (compiled by ``services.pddl.compile_task``) under the time and memory caps.

The FD task needs a goal; it is ``(arm-empty omnirob)``, true initially. The goal does
not change what the exploration grounds (every relaxed-reachable atom and action is
instantiated whatever the goal), only whether it reports the goal reachable.

One row per size, keys in the order of :data:`FIELDS`. ``*_s`` are wall-clock seconds,
``*_cpu_s`` CPU seconds of the measuring process. Fast Downward's time cap counts CPU
seconds (``fd_explore_cap`` says ``time``, ``wall`` or ``memory`` when a cap stopped it).
"""

from __future__ import annotations

import json
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from services.bench.errors import BenchError
from services.bench.fd_baseline import (
    DEFAULT_MEMORY_CAP_MB,
    DEFAULT_TIME_CAP_S,
    FdExploreResult,
    explore_in_child,
)
from services.bench.goals_child import HOUSEHOLD
from services.bench.heartbeat import Progress, run_child
from services.bench.stats import percentile
from services.pddl import Atom, compile_task, load_domain, parse_problem
from services.scenarios import household

FIELDS = (
    "objects",
    "reachability_s",
    "reachability_cpu_s",
    "root_menu_s",
    "root_menu_cpu_s",
    "refine_p50_s",
    "refine_p95_s",
    "refinements",
    "peak_rss_mb",
    "fd_explore_s",
    "fd_explore_cpu_s",
    "fd_explore_status",
    "fd_explore_cap",
    "fd_ground_actions",
)
FD_GOAL = Atom("arm-empty", (household.ROBOT,))
DEFAULT_WALKS = 50


def measure_menus(
    objects: int, seed: int, walks: int, progress: Progress = lambda _line: None
) -> dict[str, object]:
    """Run the goals child for one size; its figures with refinement percentiles."""
    command = [
        sys.executable, "-m", "services.bench.goals_child",
        "--objects", str(objects), "--seed", str(seed), "--walks", str(walks),
    ]  # fmt: skip
    done = run_child(command, f"{objects} objects: goal menus", progress)
    if done.returncode != 0:
        tail = " | ".join(done.stderr.strip().splitlines()[-5:])
        raise BenchError(f"goal-menu measurement of {objects} objects failed: {tail}")
    figures: dict[str, object] = json.loads(done.stdout)
    samples = figures.pop("refine_s")
    assert isinstance(samples, list), "the goals child prints refine_s as a list"
    figures["refine_p50_s"] = percentile(samples, 50)
    figures["refine_p95_s"] = percentile(samples, 95)
    figures["refinements"] = len(samples)
    return figures


def explore_with_fd(
    objects: int,
    seed: int,
    time_cap_s: float,
    memory_cap_mb: int,
    progress: Progress = lambda _line: None,
) -> FdExploreResult:
    """Compile the same world for Fast Downward and explore it in a capped child."""
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    world = household.generate(objects, seed)
    problem = parse_problem(world.to_pddl(), domain, f"<{world.name}>")
    task = compile_task(domain, problem, goal=FD_GOAL)
    with tempfile.TemporaryDirectory(prefix="refplan-bench-") as folder:
        domain_path, problem_path = Path(folder, "domain.pddl"), Path(folder, "problem.pddl")
        domain_path.write_text(task.domain_text, encoding="utf-8")
        problem_path.write_text(task.problem_text, encoding="utf-8")
        return explore_in_child(
            domain_path,
            problem_path,
            time_cap_s,
            memory_cap_mb,
            progress,
            what=f"{objects} objects: Fast Downward grounding",
        )


def run(
    sizes: Sequence[int],
    seed: int,
    walks: int = DEFAULT_WALKS,
    time_cap_s: float = DEFAULT_TIME_CAP_S,
    memory_cap_mb: int = DEFAULT_MEMORY_CAP_MB,
    progress: Progress = lambda line: None,
) -> list[dict[str, object]]:
    """One row per size (see the module docstring)."""
    rows = []
    for objects in sizes:
        progress(f"{objects} objects: goal menus ...")
        row = measure_menus(objects, seed, walks, progress)
        progress(
            f"{objects} objects: reachability {row['reachability_s']:.3f} s, root menu "
            f"{row['root_menu_s']:.3f} s; Fast Downward exploration ..."
        )
        fd = explore_with_fd(objects, seed, time_cap_s, memory_cap_mb, progress)
        row["fd_explore_s"] = fd.explore_s
        row["fd_explore_cpu_s"] = fd.explore_cpu_s
        row["fd_explore_status"] = str(fd.status)
        row["fd_explore_cap"] = fd.cap
        row["fd_ground_actions"] = fd.ground_actions
        progress(
            f"{objects} objects: Fast Downward {fd.status}"
            + (f" ({fd.explore_s:.3f} s)" if fd.explore_s is not None else f" ({fd.cap})")
        )
        rows.append({key: row[key] for key in FIELDS})
    return rows
