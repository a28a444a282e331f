"""Facts between the wire (`schemas.world.Fact`) and the model (`services.pddl.Fact`).

Rule: facts go on the wire sorted, so equal sets encode to equal bytes.
"""

from __future__ import annotations

from collections.abc import Iterable

from schemas.world import Fact as WireFact
from schemas.world import WorldState
from services.pddl import Fact, State


def to_wire(facts: Iterable[Fact]) -> tuple[WireFact, ...]:
    """Facts as the wire carries them, sorted (so equal sets encode equally)."""
    return tuple(WireFact(predicate=f.predicate, args=f.args) for f in sorted(facts))


def from_wire(facts: Iterable[WireFact]) -> frozenset[Fact]:
    return frozenset(Fact(f.predicate, tuple(f.args)) for f in facts)


def state_of(world: WorldState) -> State:
    return State(from_wire(world.facts))
