"""Fluents, operators with leveled preconditions, and the theory a domain supplies.

A precondition at level k is *postponed* at every planning level below k: planning at
level j assumes it true when j < k, and it becomes part of the subgoal when the step is
refined at a level >= k. An operator instance is *concrete* at level j when none of its
preconditions is postponed there; a concrete primitive is executed at once.

A *deferred* operator stands for the rest of its layer's task, left unplanned: when it
becomes the current step, the layer is planned again from the world as it is then. It
lets the top layer commit to the first part of a long conjunction only, so the time to
the first action does not grow with the conjunction.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from typing import Protocol, TypeVar

import msgspec

World = TypeVar("World", contravariant=True)


class Fluent(msgspec.Struct, frozen=True, order=True):
    """`name(args) = value`; the domain computes its value in a world (in the now)."""

    name: str
    args: tuple[str, ...] = ()
    value: str = "true"

    def __str__(self) -> str:
        text = f"{self.name}({', '.join(self.args)})"
        return text if self.value == "true" else f"{text}={self.value}"


class Precondition(msgspec.Struct, frozen=True):
    fluent: Fluent
    level: int


class Operator(msgspec.Struct, frozen=True):
    """One ground operator instance, as generated in the now by the theory."""

    name: str
    args: tuple[str, ...]
    preconditions: tuple[Precondition, ...]
    cost: float
    primitive: bool = True
    deferred: bool = False

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"

    def top_level(self) -> int:
        """The finest level any precondition waits for (0 when there is none)."""
        return max((p.level for p in self.preconditions), default=0)

    def concrete_at(self, level: int) -> bool:
        return self.top_level() <= level

    def preconditions_at(self, level: int) -> tuple[Fluent, ...]:
        """The preconditions considered when planning at ``level``."""
        return tuple(p.fluent for p in self.preconditions if p.level <= level)


class Effect(enum.Enum):
    """How an operator relates to a fluent it does not regress to another fluent."""

    ACHIEVES = "achieves"  # true after the operator whatever held before
    CLOBBERS = "clobbers"  # false after the operator: the goal cannot be regressed
    UNCHANGED = "unchanged"


class Theory(Protocol[World]):
    """What a domain tells the planner; every answer is computed from ``world`` now."""

    def holds(self, world: World, fluent: Fluent) -> bool: ...

    def achievers(
        self, world: World, fluent: Fluent, goal: frozenset[Fluent], level: int
    ) -> Iterable[Operator]:
        """Operators that make ``fluent`` true (or regress it to a weaker fluent), when
        planning at ``level`` (a theory may offer deferred operators at the top only)."""
        ...

    def rank(self, world: World, operator: Operator) -> float:
        """Among successors of equal estimate, the lowest rank is regressed first (so
        it comes last in the plan)."""
        ...

    def regress(self, world: World, fluent: Fluent, operator: Operator) -> Effect | Fluent:
        """What must hold before ``operator`` for ``fluent`` to hold after it: an Effect,
        or the weaker fluent to hold before (e.g. ClearX(v, E) -> ClearX(v, E + {o}))."""
        ...

    def consistent(self, world: World, goal: frozenset[Fluent]) -> bool:
        """False when no world satisfies all of ``goal`` (e.g. holding two objects)."""
        ...

    def lower_bound(self, world: World, goal: frozenset[Fluent]) -> float:
        """An admissible estimate of the cheapest plan reaching ``goal`` from ``world``."""
        ...
