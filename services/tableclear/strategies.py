"""The strategies compared on a table: HPN, planning everything with Fast Downward (then
executing blind, or replanning on a failed step), the seed's greedy sweep, random order.

Each run drives a `TableSim` from the scene's start until the table is cleared, the
strategy gives up, or `step_budget` primitives have run. Planning time is measured
around the decision-making calls only (the simulation's own time is not counted).
"""

from __future__ import annotations

import enum
import random
import time
from dataclasses import dataclass

from services.hpn.agent import Done, Execute, Hpn, Stuck
from services.hpn.operators import Operator
from services.tableclear.order import PickOrder, ranked
from services.tableclear.problem import WholePlan, WholePlanner
from services.tableclear.simulation import MoveBase, Perturbation, Pick, Place, Primitive, TableSim
from services.tableclear.theory import FINEST_LEVEL, TableTheory, clearing_goal
from services.tableclear.world import TableWorld

MAX_WHOLE_REPLANS = 5  # a plan that keeps failing the same way is given up on


class Strategy(enum.Enum):
    HPN = "hpn"
    FD_EXECUTE = "fd_execute"
    FD_REPLAN = "fd_replan"
    GREEDY = "greedy"
    RANDOM = "random"


@dataclass(slots=True)
class RunResult:
    success: bool
    reason: str
    time_to_first_action_s: float | None
    planning_s: float
    plan_length: int  # primitives executed
    failed_primitives: int
    base_cost: float
    arm_cost: float
    replans: int  # HPN: layers replanned by the monitor; FD: whole replans


@dataclass(slots=True)
class _Clock:
    planning_s: float = 0.0
    first_action_s: float | None = None

    def add(self, seconds: float, acting: bool) -> None:
        self.planning_s += seconds
        if acting and self.first_action_s is None:
            self.first_action_s = self.planning_s


def step_budget(world: TableWorld) -> int:
    return 12 * (len(world.cups) + 2)


def run(
    strategy: Strategy,
    world: TableWorld,
    perturbation: Perturbation,
    order: PickOrder,
    planner: WholePlanner,
    first_plan: WholePlan | None = None,
    seed: int = 0,
) -> RunResult:
    """One run. ``first_plan``: Fast Downward's plan of ``world`` when already made (the
    same for every perturbation, which only happens during execution)."""
    sim = TableSim(world, perturbation)
    match strategy:
        case Strategy.HPN:
            return _run_hpn(sim, order)
        case Strategy.FD_EXECUTE | Strategy.FD_REPLAN:
            return _run_whole(sim, planner, first_plan, strategy is Strategy.FD_REPLAN)
        case Strategy.GREEDY | Strategy.RANDOM:
            rng = random.Random(seed) if strategy is Strategy.RANDOM else None
            return _run_sweep(sim, order, rng)


def _result(sim: TableSim, clock: _Clock, reason: str, failed: int, replans: int) -> RunResult:
    success = sim.world.cleared() and not reason
    return RunResult(
        success, reason or ("" if success else "the table is not cleared"), clock.first_action_s,
        clock.planning_s, sim.executed, failed, sim.base_cost, sim.arm_cost, replans,
    )  # fmt: skip


def hpn_primitive(world: TableWorld, operator: Operator) -> Primitive:
    """The primitive of a concrete HPN operator, with the poses of the world now."""
    match operator.name:
        case "MoveBase":
            return MoveBase(int(operator.args[0].removeprefix("station")))
        case "Pick":
            return Pick(operator.args[0], world.cups[operator.args[0]])
        case "Place":
            return Place(
                operator.args[0], world.slots()[int(operator.args[1].removeprefix("slot"))]
            )
    raise ValueError(f"{operator} is not a primitive of the table")


def _run_hpn(sim: TableSim, order: PickOrder) -> RunResult:
    clock, failed = _Clock(), 0
    hpn = Hpn(TableTheory(order), clearing_goal(sim.world), FINEST_LEVEL)
    while sim.executed < step_budget(sim.world):
        started = time.perf_counter()
        hpn.set_goal(clearing_goal(sim.world))
        decision = hpn.decide(sim.world)
        clock.add(time.perf_counter() - started, isinstance(decision, Execute))
        match decision:
            case Done():
                return _result(sim, clock, "", failed, sum(hpn.stats.replans.values()))
            case Stuck(reason):
                return _result(
                    sim, clock, f"stuck: {reason}", failed, sum(hpn.stats.replans.values())
                )
            case Execute(operator):
                failed += not sim.execute(hpn_primitive(sim.world, operator)).ok
                hpn.executed(operator)
    return _result(sim, clock, "step budget spent", failed, sum(hpn.stats.replans.values()))


def _run_whole(
    sim: TableSim, planner: WholePlanner, first: WholePlan | None, replan: bool
) -> RunResult:
    clock, failed, replans = _Clock(), 0, 0
    plan = first if first is not None else planner.plan(sim.world)
    clock.add(plan.planning_s, bool(plan.primitives))
    while True:
        if not plan.primitives and not sim.world.cleared():
            return _result(sim, clock, f"Fast Downward: {plan.reason}", failed, replans)
        for primitive in plan.primitives:
            if sim.executed >= step_budget(sim.world):
                return _result(sim, clock, "step budget spent", failed, replans)
            outcome = sim.execute(primitive)
            if not outcome.ok:
                failed += 1
                if not replan:
                    return _result(
                        sim, clock, f"{primitive} failed: {outcome.reason}", failed, replans
                    )
                break
        if sim.world.cleared():
            return _result(sim, clock, "", failed, replans)
        if not replan:
            return _result(
                sim, clock, "the plan ran out, the table is not cleared", failed, replans
            )
        if replans >= MAX_WHOLE_REPLANS:
            return _result(sim, clock, f"{replans} replans, still not cleared", failed, replans)
        replans += 1
        plan = planner.plan(sim.world)
        clock.add(plan.planning_s, False)


def _run_sweep(sim: TableSim, order: PickOrder, rng: random.Random | None) -> RunResult:
    """The seed's loop: take a cup whose grasp is clear (the best by the pick order, or
    one at random), carry it to the next free slot; repeat from the world as it is."""
    clock, failed = _Clock(), 0
    while not sim.world.cleared() and sim.executed < step_budget(sim.world):
        started = time.perf_counter()
        world = sim.world
        cup = world.held
        if cup is None:
            ready = [c for c in world.cups if not world.on_tray(c) and not world.grasp_blockers(c)]
            if not ready:
                return _result(sim, clock, "no cup can be grasped", failed, 0)
            cup = rng.choice(sorted(ready)) if rng is not None else ranked(world, ready, order)[0]
        clock.add(time.perf_counter() - started, True)
        if world.held is None:
            failed += _go_near(sim, world.cups[cup])
            if not sim.execute(Pick(cup, world.cups[cup])).ok:
                failed += 1
                continue
        slot = sim.world.next_slot()
        if slot is None:
            return _result(sim, clock, "no free slot on the tray", failed, 0)
        target = sim.world.slots()[slot]
        failed += _go_near(sim, target)
        failed += not sim.execute(Place(cup, target)).ok
    return _result(sim, clock, "" if sim.world.cleared() else "step budget spent", failed, 0)


def _go_near(sim: TableSim, target: tuple[float, float]) -> int:
    """Move the base to the nearest station reaching ``target`` unless it reaches it."""
    world = sim.world
    if world.reaches(world.station, target):
        return 0
    stations = world.stations_reaching(target)
    return 0 if stations and sim.execute(MoveBase(stations[0])).ok else 1
