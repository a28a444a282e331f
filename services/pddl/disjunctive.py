"""The relaxed-applicable instances of an action whose precondition has several
alternatives (:mod:`services.pddl.alternatives`): the union of the instances of one
constraint network per alternative (:class:`~services.pddl.instances.ActionInstances`).

Candidates and instance tests take the union directly. Counting distinct argument tuples
does not add up over alternatives that overlap, so it goes by inclusion and exclusion:
the instances common to a set of alternatives are those of the network of their
conjunction, and a set whose conjunction has none within the chosen arguments is not
extended (alternatives that unify a parameter with different constants, as folding's
four directions do, never overlap). Past :data:`MAX_TERMS` networks, the count splits
on the values of one argument instead (the parts are disjoint) and recurses.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from services.pddl.instances import ActionInstances
from services.pddl.objectsets import Bits, members

MAX_TERMS = 256
"""Inclusion and exclusion over at most this many nonempty conjunctions per count."""

Conjoined = Callable[[frozenset[int]], ActionInstances]
"""The network of the conjunction of the alternatives with these indexes."""


class DisjunctiveInstances:
    """The union of the instances of an action's alternatives (none: no instance)."""

    def __init__(self, parts: Sequence[ActionInstances], conjoined: Conjoined) -> None:
        self._parts = tuple(parts)
        self._conjoined = conjoined
        self._networks: dict[frozenset[int], ActionInstances] = {
            frozenset({i}): part for i, part in enumerate(self._parts)
        }

    def candidates(self, index: int, chosen: Sequence[Bits | None]) -> Bits:
        bits = 0
        for part in self._parts:
            bits |= part.candidates(index, chosen)
        return bits

    def has_instance(self, chosen: Sequence[Bits | None]) -> bool:
        return any(part.has_instance(chosen) for part in self._parts)

    def instance_count(self, chosen: Sequence[Bits | None], limit: int | None = None) -> int:
        """The number of distinct argument tuples; with ``limit``, at most ``limit``."""
        live = [i for i, part in enumerate(self._parts) if part.has_instance(chosen)]
        if len(live) <= 1:
            return self._parts[live[0]].instance_count(chosen, limit) if live else 0
        count = self._inclusion_exclusion(live, chosen)
        if count is None:
            count = self._split(live, chosen, limit)
        return count if limit is None else min(count, limit)

    def _network(self, indexes: frozenset[int]) -> ActionInstances:
        network = self._networks.get(indexes)
        if network is None:
            network = self._conjoined(indexes)
            self._networks[indexes] = network
        return network

    def _inclusion_exclusion(self, live: list[int], chosen: Sequence[Bits | None]) -> int | None:
        """The size of the union; None past :data:`MAX_TERMS` nonempty conjunctions."""
        total, terms = 0, 0
        pending: list[tuple[frozenset[int], int]] = [
            (frozenset({i}), k) for k, i in enumerate(live)
        ]
        while pending:
            indexes, last = pending.pop()
            count = self._network(indexes).instance_count(chosen)
            if not count:
                continue  # no superset has an instance either
            terms += 1
            if terms > MAX_TERMS:
                return None
            total += count if len(indexes) % 2 else -count
            pending += [(indexes | {live[k]}, k) for k in range(last + 1, len(live))]
        return total

    def _split(self, live: list[int], chosen: Sequence[Bits | None], limit: int | None) -> int:
        """The count as a sum over the values of the argument with the fewest candidates
        (more than one), each part counted on its own."""
        options = []
        for index in range(len(chosen)):
            bits = 0
            for i in live:
                bits |= self._parts[i].candidates(index, chosen)
            if bits.bit_count() > 1:
                options.append((bits.bit_count(), index, bits))
        if not options:
            return 1  # every argument has one candidate: the one tuple is an instance
        _, index, bits = min(options)
        count = 0
        for value in members(bits):
            narrowed = [*chosen[:index], 1 << value, *chosen[index + 1 :]]
            count += self.instance_count(narrowed, None if limit is None else limit - count)
            if limit is not None and count >= limit:
                break
        return count
