"""A growing store of ground atoms with hash indexes, for lifted joins.

Atoms are kept as argument tuples per predicate (an object-fluent value is the last
argument). An index on a list of argument positions maps the values at those positions
to the atoms that have them; it is built on first request and kept current as atoms are
added, so joins of the fixpoint and later queries share it.
"""

from __future__ import annotations

from collections.abc import Iterable, Set

Key = tuple[str, ...]
Args = tuple[str, ...]


class Relations:
    def __init__(self) -> None:
        self._atoms: dict[str, set[Args]] = {}
        self._indexes: dict[str, dict[tuple[int, ...], dict[Key, list[Args]]]] = {}

    def atoms(self, predicate: str) -> Set[Args]:
        """The argument tuples of ``predicate`` (a live, read-only view)."""
        return self._atoms.get(predicate, frozenset())

    def predicates(self) -> Iterable[str]:
        return self._atoms.keys()

    def add(self, predicate: str, atoms: Iterable[Args]) -> set[Args]:
        """Add atoms; returns the ones that were new."""
        known = self._atoms.setdefault(predicate, set())
        new = {a for a in atoms if a not in known}
        known |= new
        for positions, index in self._indexes.get(predicate, {}).items():
            _insert(index, positions, new)
        return new

    def index(self, predicate: str, positions: tuple[int, ...]) -> dict[Key, list[Args]]:
        by_positions = self._indexes.setdefault(predicate, {})
        index = by_positions.get(positions)
        if index is None:
            index = {}
            _insert(index, positions, self.atoms(predicate))
            by_positions[positions] = index
        return index

    def __len__(self) -> int:
        return sum(len(atoms) for atoms in self._atoms.values())


def _insert(index: dict[Key, list[Args]], positions: tuple[int, ...], atoms: Iterable[Args]):
    for args in atoms:
        key = tuple(args[p] for p in positions)
        bucket = index.get(key)
        if bucket is None:
            index[key] = [args]
        else:
            bucket.append(args)
