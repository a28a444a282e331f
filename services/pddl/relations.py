"""A growing store of named relations over object ids, for the relaxed fixpoint.

Each name (a predicate, a function with its value appended, or an intermediate relation
of the fixpoint) holds one :class:`~services.pddl.factorised.Factorised` relation; adding
to it returns exactly the part that was new, which drives semi-naive evaluation.
"""

from __future__ import annotations

from collections.abc import ItemsView, Iterable

from services.pddl.factorised import Factorised


class Relations:
    def __init__(self) -> None:
        self._relations: dict[str, Factorised] = {}

    def get(self, name: str) -> Factorised | None:
        """The relation stored under ``name``; None if nothing was ever added to it."""
        return self._relations.get(name)

    def names(self) -> Iterable[str]:
        return self._relations.keys()

    def items(self) -> ItemsView[str, Factorised]:
        """Each name with its relation, in the order the names were first added."""
        return self._relations.items()

    def add(self, name: str, relation: Factorised) -> Factorised:
        """Add the tuples of ``relation``; returns the ones that were new."""
        known = self._relations.get(name)
        if known is None:
            self._relations[name] = relation
            return relation
        new = relation.difference(known)
        if new:
            self._relations[name] = known.union(new)
        return new

    def tuple_count(self) -> int:
        """Tuples over all names, counted from the products."""
        return sum(relation.count() for relation in self._relations.values())

    def box_count(self) -> int:
        """Boxes over all names: the size of the factorised store."""
        return sum(len(relation.boxes()) for relation in self._relations.values())
