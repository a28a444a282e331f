"""Sets of objects as bitsets over dense object ids.

Each object of a problem gets a dense id; a set of objects is a Python ``int`` with bit
``i`` set for the object of id ``i``, so intersection, union, difference, subset tests
and cardinality are single integer operations (``a & b``, ``a | b``, ``a & ~b``,
``a & ~b == 0``, ``a.bit_count()``). An int costs memory up to its highest bit, so ids go
to the objects of the rarest types first: sets of rooms, robots or drinks stay a word
wide even among ten thousand cups.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping

import numpy as np

Bits = int
"""A set of object ids: bit ``i`` set iff id ``i`` is a member."""

_NUMPY_FROM = 32
"""Sets with at least this many members are converted through numpy, not bit by bit."""


def members(bits: Bits) -> Iterator[int]:
    """The ids in ``bits``, ascending."""
    if bits.bit_count() < _NUMPY_FROM:
        while bits:
            low = bits & -bits
            yield low.bit_length() - 1
            bits ^= low
    else:
        yield from ids_array(bits).tolist()


def ids_array(bits: Bits) -> np.ndarray:
    """The ids in ``bits`` as an ascending numpy array."""
    raw = np.frombuffer(bits.to_bytes((bits.bit_length() + 7) // 8, "little"), np.uint8)
    return np.flatnonzero(np.unpackbits(raw, bitorder="little"))


def from_ids(ids: Iterable[int]) -> Bits:
    """The set of ``ids`` (repeats allowed)."""
    ids = list(ids)
    if len(ids) < _NUMPY_FROM:
        bits = 0
        for i in ids:
            bits |= 1 << i
        return bits
    flags = np.zeros(max(ids) + 1, np.bool_)
    flags[ids] = True
    return int.from_bytes(np.packbits(flags, bitorder="little").tobytes(), "little")


class ObjectIndex:
    """Dense ids for named objects, and conversion of name sets to bitsets and back.

    Ids follow the order of the names given; names outside the index have no id: they
    are dropped from sets converted to bits, and :meth:`get` gives None for them.
    """

    def __init__(self, names: Iterable[str]) -> None:
        self._names = list(dict.fromkeys(names))
        self._ids = {name: i for i, name in enumerate(self._names)}
        self._name_array = np.array(self._names, dtype=object)

    @staticmethod
    def ordered(types: Mapping[str, str]) -> list[str]:
        """Object names (name -> type) ordered rarest type first, then by type and name."""
        sizes: dict[str, int] = {}
        for type_name in types.values():
            sizes[type_name] = sizes.get(type_name, 0) + 1
        return sorted(types, key=lambda name: (sizes[types[name]], types[name], name))

    def __len__(self) -> int:
        return len(self._names)

    def id(self, name: str) -> int:
        """The id of an indexed name (KeyError for any other)."""
        return self._ids[name]

    def get(self, name: str) -> int | None:
        return self._ids.get(name)

    def name(self, object_id: int) -> str:
        return self._names[object_id]

    def bits(self, names: Iterable[str]) -> Bits:
        ids = self._ids
        return from_ids(ids[name] for name in names if name in ids)

    def names(self, bits: Bits) -> frozenset[str]:
        if bits.bit_count() < _NUMPY_FROM:
            return frozenset(self._names[i] for i in members(bits))
        return frozenset(self._name_array[ids_array(bits)].tolist())
