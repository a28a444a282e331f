"""A small theory for the HPN unit tests: walk to a goal room through doors.

Fluents: ``At()=room``, ``Open(room)``, ``HasKey``/``NoKey``. ``Move(a, b)`` needs to be
in ``a`` (level 0) and the door of ``b`` open (level 1); ``Unlock(b)`` needs the key
and ``Break(b)`` needs no key (level 1 both). The world is a frozenset of fluents.
"""

from __future__ import annotations

from collections.abc import Iterable

from services.hpn.operators import Effect, Fluent, Operator, Precondition

World = frozenset[Fluent]


def at(room: str) -> Fluent:
    return Fluent("At", (), room)


def is_open(room: str) -> Fluent:
    return Fluent("Open", (room,))


HAS_KEY = Fluent("HasKey")
NO_KEY = Fluent("NoKey")


class Rooms:
    def __init__(self, edges: dict[tuple[str, str], float]) -> None:
        self.edges = edges

    def move(self, a: str, b: str) -> Operator:
        pre = (Precondition(at(a), 0), Precondition(is_open(b), 1))
        return Operator("Move", (a, b), pre, self.edges[a, b])

    def holds(self, world: World, fluent: Fluent) -> bool:
        return fluent in world

    def achievers(
        self, world: World, fluent: Fluent, goal: frozenset[Fluent], level: int
    ) -> Iterable[Operator]:
        if fluent.name == "At":
            for a, b in self.edges:
                if b == fluent.value:
                    yield self.move(a, b)
        elif fluent.name == "Open":
            yield Operator("Unlock", fluent.args, (Precondition(HAS_KEY, 1),), 1.0)
            yield Operator("Break", fluent.args, (Precondition(NO_KEY, 1),), 5.0)

    def rank(self, world: World, operator: Operator) -> float:
        return 0.0

    def regress(self, world: World, fluent: Fluent, operator: Operator) -> Effect | Fluent:
        if fluent.name == "At" and operator.name == "Move":
            return Effect.ACHIEVES if fluent.value == operator.args[1] else Effect.CLOBBERS
        if (
            fluent.name == "Open"
            and operator.name in ("Unlock", "Break")
            and fluent.args == operator.args
        ):
            return Effect.ACHIEVES
        return Effect.UNCHANGED

    def consistent(self, world: World, goal: frozenset[Fluent]) -> bool:
        return len({f.value for f in goal if f.name == "At"}) <= 1 and not {HAS_KEY, NO_KEY} <= goal

    def lower_bound(self, world: World, goal: frozenset[Fluent]) -> float:
        return 0.0
