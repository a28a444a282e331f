"""Clearing a table of N cups onto a tray: HPN against planning everything first.

For each size N (3 is the seed's own scene; others are generated with --seed: cups in
blocking pairs, the tray's room limited to N + 2 slots), in the symbolic-geometric
simulation, each strategy runs once undisturbed and once per perturbation of the suite
(each happens as the first cup is lifted, except the failed grasp, which is the first):
a cup still on the table moved, removed, or put on the tray by someone else, a cup
added, the tray moved (with the cups on it), the first grasp closing on nothing.

Strategies: hpn (hierarchical planning in the now, pick order --pick-order breaking ties
of equal cost), fd_execute (Fast Downward plans the whole task with --fd-search, by
default lama-first, satisficing; astar-lmcut is cost-optimal but solves only small
tables within the cap; then the plan runs blind), fd_replan (the same, planning again from the world after a failed step
or an unfinished plan), greedy (the seed's sweep: the best graspable cup by
--pick-order, re-chosen from the world after every cup), random (a graspable cup at
random, seeded).

Per size and strategy, from the undisturbed run: time_to_first_action_s, planning_s
(all decision time), plan_length (primitives executed), execution_cost (base travel and
the hand's path with its lifts, metres) and gap_to_optimum (against the exact optimum by
dynamic programming over subsets, computed up to --dp-max-cups cups, null beyond);
then success per perturbation with the reason of each failure. Fast Downward's first
plan of a scene is made once and shared by its runs (the perturbations happen later).
Times are wall-clock seconds on this machine.
"""

from __future__ import annotations

from collections.abc import Callable

from services.bench.errors import BenchError
from services.tableclear.generator import generate_scene
from services.tableclear.optimum import DEFAULT_MAX_CUPS, optimal_cost
from services.tableclear.order import PickOrder
from services.tableclear.problem import DEFAULT_FD_SEARCH, WholePlanner
from services.tableclear.scene import Scene, seed_scene
from services.tableclear.simulation import Perturbation
from services.tableclear.strategies import RunResult, Strategy
from services.tableclear.strategies import run as run_strategy
from services.tableclear.world import TableWorld

DEFAULT_CUPS = (3, 5, 10, 20)
DEFAULT_FD_TIME_CAP_S = 30.0
SEED_SIZE = 3


def scene_of(cups: int, seed: int) -> Scene:
    base = seed_scene()
    return base if cups == SEED_SIZE else generate_scene(base, cups, seed)


def run(
    sizes: list[int],
    seed: int,
    order: PickOrder,
    fd_time_cap_s: float = DEFAULT_FD_TIME_CAP_S,
    dp_max_cups: int = DEFAULT_MAX_CUPS,
    strategies: tuple[Strategy, ...] = tuple(Strategy),
    fd_search: str = DEFAULT_FD_SEARCH,
    progress: Callable[[str], None] = lambda line: None,
) -> dict[str, object]:
    rows: list[dict[str, object]] = []
    try:
        planner = WholePlanner(fd_time_cap_s, fd_search)
    except ValueError as error:
        raise BenchError(f"--fd-search: {error}") from None
    try:
        for size in sizes:
            if size < 1:
                raise BenchError(f"--cups: a table needs at least 1 cup, got {size}")
            try:
                world = TableWorld.initial(scene_of(size, seed))
            except ValueError as error:
                raise BenchError(f"--cups {size}: {error}") from None
            progress(f"{size} cups: exact optimum (up to {dp_max_cups} cups)")
            optimum = optimal_cost(world, dp_max_cups)
            first_plan = None
            if Strategy.FD_EXECUTE in strategies or Strategy.FD_REPLAN in strategies:
                progress(
                    f"{size} cups: Fast Downward plans the whole task (cap {fd_time_cap_s:g} s)"
                )
                first_plan = planner.plan(world)
            for strategy in strategies:
                progress(f"{size} cups: {strategy.value}")
                results = {
                    p: run_strategy(strategy, world, p, order, planner, first_plan, seed)
                    for p in Perturbation
                }
                row = _row(size, strategy, results, optimum)
                if strategy in (Strategy.FD_EXECUTE, Strategy.FD_REPLAN):
                    row["fd_search"] = fd_search
                rows.append(row)
    finally:
        planner.stop()
    return {
        "pick_order": order.value,
        "seed": seed,
        "fd_search": fd_search,
        "fd_time_cap_s": fd_time_cap_s,
        "optimum": f"dynamic programming over subsets, computed up to {dp_max_cups} cups",
        "rows": rows,
    }


def _row(
    size: int, strategy: Strategy, results: dict[Perturbation, RunResult], optimum: float | None
) -> dict[str, object]:
    nominal = results[Perturbation.NONE]
    cost = nominal.base_cost + nominal.arm_cost
    gap = None if optimum is None or not nominal.success else round((cost - optimum) / optimum, 4)
    disturbed = {p: r for p, r in results.items() if p is not Perturbation.NONE}
    return {
        "cups": size,
        "strategy": strategy.value,
        "success_undisturbed": nominal.success,
        "time_to_first_action_s": _round(nominal.time_to_first_action_s),
        "planning_s": _round(nominal.planning_s),
        "plan_length": nominal.plan_length,
        "execution_cost": {
            "base": round(nominal.base_cost, 3),
            "arm": round(nominal.arm_cost, 3),
            "total": round(cost, 3),
        },
        "optimum": None if optimum is None else round(optimum, 3),
        "gap_to_optimum": gap,
        "success": {p.value: r.success for p, r in disturbed.items()},
        "success_rate": round(sum(r.success for r in disturbed.values()) / len(disturbed), 3),
        "failures": {p.value: r.reason for p, r in results.items() if not r.success},
        "replans": {p.value: r.replans for p, r in results.items() if r.replans},
    }


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 4)
