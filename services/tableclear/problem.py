"""The table as a PDDL problem of domains/tableclear/domain.pddl, planned whole by Fast
Downward, and its plan as primitives with the poses of the world it was planned in."""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from pathlib import Path

from services.pddl.compile import compile_task
from services.pddl.errors import PddlError
from services.pddl.fast_downward import FastDownward, PlanOutcome
from services.pddl.model import Domain
from services.pddl.parser import load_domain, parse_problem
from services.tableclear.simulation import MoveBase, Pick, Place, Primitive
from services.tableclear.world import Point, TableWorld, arm_cost, base_cost

DOMAIN_FILE = Path(__file__).resolve().parents[2] / "domains" / "tableclear" / "domain.pddl"
_END = "slot-end"  # the place after the last slot: nothing is ever placed there
_HAND = "hand-start"

# Fast Downward searches by name. lama-first (greedy, FF and landmarks, no optimality
# guarantee) plans 20 cups in seconds; A* with LM-cut is cost-optimal but runs out of
# its cap from about 10 cups (both need the domain to be free of axioms, which it is).
FD_SEARCHES: dict[str, tuple[str, ...]] = {
    "lama-first": ("--alias", "lama-first"),
    "astar-lmcut": ("--search", "astar(lmcut())"),
}
DEFAULT_FD_SEARCH = "lama-first"


@dataclass(frozen=True, slots=True)
class WholePlan:
    outcome: PlanOutcome
    primitives: tuple[Primitive, ...]
    cost_mm: int | None
    reason: str
    planning_s: float  # wall-clock seconds of writing, translating and searching


def _mm(metres: float) -> int:
    return round(metres * 1000)


def problem_text(world: TableWorld) -> tuple[str, dict[str, Point]]:
    """The problem of ``world`` and the pose of each place it names."""
    scene = world.scene
    places: dict[str, Point] = {}
    cup_place: dict[str, str] = {}
    for cup, pose in sorted(world.cups.items()):
        if world.on_tray(cup):
            continue
        cup_place[cup] = f"at-{cup}"
        places[f"at-{cup}"] = pose
    slots = world.slots()
    first = world.next_slot()
    free = (
        [i for i in range(first, len(slots)) if world.free_at(slots[i])]
        if first is not None
        else []
    )
    for index in free:
        places[f"slot{index}"] = slots[index]
    places[_HAND] = world.ee
    stations = range(len(scene.robot.stations_y_m))
    waiting = sorted(cup_place) + ([world.held] if world.held else [])
    on_tray = sorted(cup for cup in world.cups if cup not in cup_place)
    # Cups already on the tray are objects too: one may stand in a corridor.
    facts = [f"(base-at st{world.station})", f"(ee-at {_HAND})"]
    facts += [f"(on-tray {cup})" for cup in on_tray]
    facts.append(f"(holding {world.held})" if world.held else "(hand-empty)")
    facts += [f"(home {world.held} {_HAND})"] if world.held else []
    facts += [f"(rest {name})" for name in places if name.startswith("slot")] + [f"(rest {_HAND})"]
    clearance, most = _clearance_facts(world, cup_place, {i: slots[i] for i in free})
    facts += clearance
    for cup, place in cup_place.items():
        facts += [f"(on-table {cup})", f"(cup-at {cup} {place})", f"(home {cup} {place})"]
    chain = [f"slot{i}" for i in free] + [_END]
    if free:
        facts.append(f"(slot-open {chain[0]})")
    facts += [f"(next-slot {a} {b})" for a, b in itertools.pairwise(chain)]
    for station in stations:
        facts += [
            f"(reaches st{station} {name})"
            for name, pose in places.items()
            if world.reaches(station, pose)
        ]
        facts += [
            f"(= (base-cost st{station} st{to}) {_mm(base_cost(scene, station, to))})"
            for to in stations
        ]
    targets = [name for name in places if name != _HAND]
    for start, start_pose in places.items():
        facts += [
            f"(= (arm-cost {start} {to}) {_mm(arm_cost(scene, start_pose, places[to]))})"
            for to in targets
        ]
    facts.append("(= (total-cost) 0)")
    cups = " ".join([*waiting, *on_tray])
    objects = f"    {cups} - cup\n" if cups else ""
    objects += f"    {' '.join([*places, _END])} - place\n"
    objects += f"    {' '.join(f'st{s}' for s in stations)} - station\n"
    if most:
        objects += f"    {' '.join(f'n{k}' for k in range(1, most + 1))} - count\n"
    goal = " ".join(f"(on-tray {cup})" for cup in waiting)
    text = (
        "(define (problem tableclear-now) (:domain tableclear)\n"
        f"  (:objects\n{objects}  )\n"
        "  (:init\n    " + "\n    ".join(facts) + ")\n"
        f"  (:goal (and {goal} (hand-empty)))\n"
        "  (:metric minimize (total-cost)))\n"
    )
    return text, places


def _clearance_facts(
    world: TableWorld, cup_place: dict[str, str], slots: dict[int, Point]
) -> tuple[list[str], int]:
    """What keeps a grasp or a place from being made, and the largest count involved.

    A cup's grasp waits for the cups on the table in its corridor to be lifted; a slot
    waits for the cups on the table in its place corridor to be lifted, and for those
    whose grasp corridor a cup in the slot would stand in (usually none: the tray is
    away from the table's cups, but not once it has been moved beside them). A cup on
    the tray never leaves, so one in a corridor counts for ever."""
    facts: list[str] = []
    most = 0
    on_tray = [cup for cup in world.cups if cup not in cup_place]
    for cup in cup_place:
        corridor = world.corridor(world.cups[cup])
        blockers = [b for b in cup_place if b != cup and world.stands_in(corridor, world.cups[b])]
        stuck = sum(world.stands_in(corridor, world.cups[t]) for t in on_tray)
        facts += [f"(blocks {b} {cup})" for b in blockers]
        facts.append(f"(blockers {cup} n{len(blockers) + stuck})")
        most = max(most, len(blockers) + stuck)
    for index, pose in slots.items():
        corridor = world.corridor(pose)
        waits = [
            cup
            for cup in cup_place
            if world.stands_in(corridor, world.cups[cup])
            or world.stands_in(world.corridor(world.cups[cup]), pose)
        ]
        stuck = sum(world.stands_in(corridor, world.cups[t]) for t in on_tray)
        facts += [f"(waits slot{index} {cup})" for cup in waits]
        facts.append(f"(slot-waits slot{index} n{len(waits) + stuck})")
        most = max(most, len(waits) + stuck)
    facts += [f"(count-pred n{k} n{k - 1})" for k in range(1, most + 1)]
    return facts, most


class WholePlanner:
    """Plans the whole task with Fast Downward from a world (one domain parse)."""

    def __init__(self, time_limit_s: float, search: str = DEFAULT_FD_SEARCH) -> None:
        if search not in FD_SEARCHES:
            known = ", ".join(FD_SEARCHES)
            raise ValueError(f"unknown Fast Downward search {search!r} (known: {known})")
        self._domain: Domain = load_domain(DOMAIN_FILE)
        self._runner = FastDownward()
        self._time_limit_s = time_limit_s
        self.search = search
        self._search = FD_SEARCHES[search]

    def plan(self, world: TableWorld) -> WholePlan:
        started = time.perf_counter()
        text, places = problem_text(world)
        try:
            problem = parse_problem(text, self._domain, "<tableclear problem>")
            result = self._runner.run(
                compile_task(self._domain, problem), self._search, self._time_limit_s
            )
        except PddlError as error:
            reason = f"the problem of this world does not check: {error}"
            return WholePlan(PlanOutcome.ERROR, (), None, reason, time.perf_counter() - started)
        if result.outcome is not PlanOutcome.SOLVED:
            reason = result.reason or result.outcome.value
            return WholePlan(result.outcome, (), None, reason, time.perf_counter() - started)
        primitives: list[Primitive] = []
        for step in result.steps:
            match step.action:
                case "move-base":
                    primitives.append(MoveBase(int(step.args[1].removeprefix("st"))))
                case "pick":
                    primitives.append(Pick(step.args[0], places[step.args[1]]))
                case "place":
                    primitives.append(Place(step.args[0], places[step.args[1]]))
        return WholePlan(
            result.outcome, tuple(primitives), result.cost, "", time.perf_counter() - started
        )

    def stop(self) -> None:
        self._runner.stop()
