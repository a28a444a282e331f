"""The table-clearing task as an HPN theory: fluents computed from the table's geometry
in the now, and the operators Place, Pick and MoveBase with leveled preconditions.

Fluents:
- ``In(c, tray)``: the cup's disc lies inside the tray;
- ``Holding()=c`` (or ``=none``): the cup in the hand;
- ``ClearX(v, e...)``: no cup but those in ``e`` overlaps the swept volume ``v``, the
  corridor of a grasp (``grasp:c``, from the cup's current pose) or of a place
  (``place:slotK``); a cup held or on the tray has no grasp corridor;
- ``Reaches(t)``: the arm reaches target ``t`` (a cup or a slot) from the base now.

Levels: ``Place(c, slotK)`` needs the cup's grasp corridor clear at level 0 (so the
abstract plan orders blockers first), the cup in the hand at 1, and the slot's reach and
corridor at 2; ``Pick(c)`` needs the hand empty and its corridor clear at 1 and reach at
2; ``MoveBase`` needs nothing.

The top level commits to one cup: with two or more cups to put away and the hand to end
empty, its only operator is ``Later(rest)``, deferred (planned again when reached), for
every cup but the first: the cup in the hand, or else the best graspable cup by the pick
order. The top plan is then ``Place(first), Later(rest)`` whatever the number of cups,
and the cups after the first are ordered in the world as it is once the first is away.

Lower bound (admissible): the sum, over the cups the goal wants on the tray and not
there, of their Place cost (each needs a Place of its own, and costs are those of the
now), plus a grasp's lift when the goal wants a cup in the hand that is not.
"""

from __future__ import annotations

from collections.abc import Iterable

from services.hpn.operators import Effect, Fluent, Operator, Precondition
from services.tableclear.order import PickOrder, ranked, score
from services.tableclear.scene import Rect
from services.tableclear.world import Point, TableWorld, arm_cost, base_cost

TRAY = "tray"
NONE = "none"
FINEST_LEVEL = 2


def in_tray(cup: str) -> Fluent:
    return Fluent("In", (cup, TRAY))


def holding(cup: str | None) -> Fluent:
    return Fluent("Holding", (), cup or NONE)


def clear(volume: str, excepted: Iterable[str]) -> Fluent:
    return Fluent("ClearX", (volume, *sorted(set(excepted))))


def reaches(target: str) -> Fluent:
    return Fluent("Reaches", (target,))


def slot_name(index: int) -> str:
    return f"slot{index}"


def clearing_goal(world: TableWorld) -> frozenset[Fluent]:
    """Every cup of the world on the tray, the hand empty."""
    return frozenset({*(in_tray(cup) for cup in world.all_cups()), holding(None)})


class TableTheory:
    def __init__(self, order: PickOrder) -> None:
        self.order = order
        # The cups in each corridor, for the one world the search plans in (worlds are
        # immutable; the reference keeps the identity from being reused).
        self._world: TableWorld | None = None
        self._in_corridor: dict[str, tuple[str, ...] | None] = {}
        self._next_slot: int | None = None
        self._deferring: dict[frozenset[Fluent], Operator | None] = {}

    def _remember(self, world: TableWorld) -> None:
        if world is not self._world:
            self._world, self._in_corridor, self._next_slot = world, {}, world.next_slot()
            self._deferring = {}

    def next_slot(self, world: TableWorld) -> int | None:
        self._remember(world)
        return self._next_slot

    def occupants(self, world: TableWorld, volume_name: str) -> tuple[str, ...] | None:
        """The cups in the named corridor now (None: no such corridor, e.g. a held cup)."""
        self._remember(world)
        if volume_name not in self._in_corridor:
            volume = self.volume(world, volume_name)
            self._in_corridor[volume_name] = None if volume is None else world.occupants(volume)
        return self._in_corridor[volume_name]

    def _blocking(
        self, world: TableWorld, volume_name: str, excepted: Iterable[str]
    ) -> tuple[str, ...]:
        found = self.occupants(world, volume_name)
        skip = set(excepted)
        return () if found is None else tuple(cup for cup in found if cup not in skip)

    # -- geometry in the now -------------------------------------------------------
    def target_pose(self, world: TableWorld, target: str) -> Point | None:
        if target.startswith("slot"):
            slots = world.slots()
            index = int(target.removeprefix("slot"))
            return slots[index] if index < len(slots) else None
        return world.cups.get(target)

    def volume(self, world: TableWorld, name: str) -> Rect | None:
        """The corridor named ``name`` now; None when there is none to keep clear: a
        cup in the hand, or already on the tray, has no grasp corridor any more."""
        kind, _, target = name.partition(":")
        pose = self.target_pose(world, target)
        if pose is None or kind not in ("grasp", "place"):
            return None
        if kind == "grasp" and world.on_tray(target):
            return None
        return world.corridor(pose)

    def holds(self, world: TableWorld, fluent: Fluent) -> bool:
        match fluent.name:
            case "In":
                return world.on_tray(fluent.args[0])
            case "Holding":
                return (world.held or NONE) == fluent.value
            case "ClearX":
                return not self._blocking(world, fluent.args[0], fluent.args[1:])
            case "Reaches":
                pose = self.target_pose(world, fluent.args[0])
                return pose is not None and world.reaches(world.station, pose)
        raise ValueError(f"unknown fluent {fluent}")

    # -- operators -----------------------------------------------------------------
    def place(self, world: TableWorld, cup: str, slot: int) -> Operator:
        slot_pose = world.slots()[slot]
        start = world.cups.get(cup, world.ee)
        preconditions = [Precondition(holding(cup), 1)]
        if cup in world.cups:
            preconditions.append(Precondition(clear(f"grasp:{cup}", [cup]), 0))
        preconditions += [
            Precondition(reaches(slot_name(slot)), 2),
            Precondition(clear(f"place:{slot_name(slot)}", []), 2),
        ]
        return Operator(
            "Place",
            (cup, slot_name(slot)),
            tuple(preconditions),
            arm_cost(world.scene, start, slot_pose),
        )

    def pick(self, world: TableWorld, cup: str) -> Operator:
        pre = (
            Precondition(holding(None), 1),
            Precondition(clear(f"grasp:{cup}", [cup]), 1),
            Precondition(reaches(cup), 2),
        )
        return Operator("Pick", (cup,), pre, arm_cost(world.scene, world.ee, world.cups[cup]))

    def move_base(self, world: TableWorld, station: int) -> Operator:
        return Operator(
            "MoveBase", (f"station{station}",), (), base_cost(world.scene, world.station, station)
        )

    def later(self, world: TableWorld, cups: Iterable[str], slot: int) -> Operator:
        """Every cup of ``cups`` put away, the hand empty at the end: planned when reached.
        Its cost is the sum of their Place costs now, the bound ``lower_bound`` counts."""
        chosen = tuple(sorted(cups))
        cost = sum(self.place(world, cup, slot).cost for cup in chosen)
        return Operator("Later", chosen, (), cost, primitive=False, deferred=True)

    def deferring(self, world: TableWorld, goal: frozenset[Fluent]) -> Operator | None:
        """``Later`` for all but the first cup of ``goal`` (see the module's docstring), or
        None when the goal has fewer than two cups to put away or no first cup to take."""
        self._remember(world)
        if goal in self._deferring:
            return self._deferring[goal]
        found: Operator | None = None
        slot = self._next_slot
        wanted = sorted(f.args[0] for f in goal if f.name == "In" and not world.on_tray(f.args[0]))
        if slot is not None and len(wanted) >= 2 and holding(None) in goal:
            if world.held is not None:
                first = [world.held] if world.held in wanted else []
            else:
                ready = [
                    cup
                    for cup in wanted
                    if cup in world.cups and self.holds(world, clear(f"grasp:{cup}", [cup]))
                ]
                first = ranked(world, ready, self.order)[:1]
            if first:
                found = self.later(world, [cup for cup in wanted if cup != first[0]], slot)
        self._deferring[goal] = found
        return found

    def achievers(
        self, world: TableWorld, fluent: Fluent, goal: frozenset[Fluent], level: int
    ) -> Iterable[Operator]:
        if level == 0 and (fluent.name == "In" or fluent == holding(None)):
            later = self.deferring(world, goal)
            if later is not None:
                yield later
                return
        slot = self.next_slot(world)
        match fluent.name:
            case "In":
                cup = fluent.args[0]
                if slot is not None and (cup in world.cups or world.held == cup):
                    yield self.place(world, cup, slot)
            case "Holding":
                if fluent.value == NONE:
                    if world.held is not None and slot is not None:
                        yield self.place(world, world.held, slot)
                elif fluent.value in world.cups and not world.on_tray(fluent.value):
                    yield self.pick(world, fluent.value)
            case "ClearX":
                if slot is not None:
                    for cup in self._blocking(world, fluent.args[0], fluent.args[1:]):
                        yield self.place(world, cup, slot)
            case "Reaches":
                pose = self.target_pose(world, fluent.args[0])
                if pose is not None:
                    for station in world.stations_reaching(pose):
                        yield self.move_base(world, station)

    def rank(self, world: TableWorld, operator: Operator) -> float:
        """Regression finds the last step first: the cup the pick order wants last."""
        cup = operator.args[0] if operator.name in ("Place", "Pick") else ""
        return -score(world, cup, self.order) if cup in world.cups else 0.0

    def regress(self, world: TableWorld, fluent: Fluent, operator: Operator) -> Effect | Fluent:
        if operator.name == "Later":
            if fluent.name == "In":
                return Effect.ACHIEVES if fluent.args[0] in operator.args else Effect.UNCHANGED
            if fluent.name == "Holding" and fluent.value == NONE:
                return Effect.ACHIEVES
            return Effect.CLOBBERS  # it moves cups and the base in ways not planned yet
        moved = operator.args[0] if operator.name in ("Place", "Pick") else None
        match fluent.name:
            case "In":
                if moved != fluent.args[0]:
                    return Effect.UNCHANGED
                return Effect.ACHIEVES if operator.name == "Place" else Effect.CLOBBERS
            case "Holding":
                if moved is None:
                    return Effect.UNCHANGED
                after = moved if operator.name == "Pick" else NONE
                return Effect.ACHIEVES if fluent.value == after else Effect.CLOBBERS
            case "ClearX":
                return self._regress_clear(world, fluent, operator, moved)
            case "Reaches":
                if operator.name != "MoveBase":
                    return Effect.UNCHANGED
                station = int(operator.args[0].removeprefix("station"))
                pose = self.target_pose(world, fluent.args[0])
                return (
                    Effect.ACHIEVES
                    if pose is not None and world.reaches(station, pose)
                    else Effect.CLOBBERS
                )
        raise ValueError(f"unknown fluent {fluent}")

    def _regress_clear(
        self, world: TableWorld, fluent: Fluent, operator: Operator, moved: str | None
    ) -> Effect | Fluent:
        excepted = frozenset(fluent.args[1:])
        if moved is None or moved in excepted:
            return Effect.UNCHANGED
        volume = self.volume(world, fluent.args[0])
        if volume is None:
            return Effect.UNCHANGED
        if operator.name == "Place":
            slot_pose = self.target_pose(world, operator.args[1])
            if slot_pose is not None and volume.overlaps_disc(*slot_pose, world.scene.cup_radius_m):
                return Effect.CLOBBERS
        if moved in self._blocking(world, fluent.args[0], ()):
            return clear(fluent.args[0], excepted | {moved})
        return Effect.UNCHANGED

    def consistent(self, world: TableWorld, goal: frozenset[Fluent]) -> bool:
        held = {f.value for f in goal if f.name == "Holding"}
        if len(held) > 1 or any(in_tray(cup) in goal for cup in held):
            return False
        cups = set(world.all_cups())
        wanted = {f.args[0] for f in goal if f.name == "In"}
        if not wanted <= cups:
            return False
        if not self._clearable(world, goal, wanted):
            return False
        stations: set[int] | None = None
        for fluent in goal:
            if fluent.name == "Reaches":
                pose = self.target_pose(world, fluent.args[0])
                found = set(world.stations_reaching(pose)) if pose is not None else set()
                stations = found if stations is None else stations & found
        return stations is None or bool(stations)

    def _clearable(self, world: TableWorld, goal: frozenset[Fluent], wanted: set[str]) -> bool:
        """False when a corridor must be clear of a cup still on the table whose In is
        no longer wanted: a later step of the plan carries it, so it still stands there
        and only carrying it twice would clear the corridor (never needed: the tray is
        the only place a cup goes). Likewise for the grasp corridor of a cup still
        wanted: its Place, earlier in the plan, will want it clear (this lookahead keeps
        the abstract plan serializable and the search from trying hopeless orders)."""
        for cup in wanted:
            if cup not in world.cups or world.on_tray(cup):
                continue
            blockers = self._blocking(world, f"grasp:{cup}", (cup,))
            if any(b not in wanted and not world.on_tray(b) for b in blockers):
                return False
        for fluent in goal:
            if fluent.name == "ClearX":
                blocking = self._blocking(world, fluent.args[0], fluent.args[1:])
                if any(cup not in wanted and not world.on_tray(cup) for cup in blocking):
                    return False
        return True

    def lower_bound(self, world: TableWorld, goal: frozenset[Fluent]) -> float:
        slot = self.next_slot(world)
        total = 0.0
        for fluent in goal:
            if fluent.name == "In" and not world.on_tray(fluent.args[0]) and slot is not None:
                total += self.place(world, fluent.args[0], slot).cost
            elif fluent.name == "Holding" and fluent.value != NONE and world.held != fluent.value:
                total += 2 * world.scene.robot.lift_m
        return total
