"""Relations over objects as unions of cross products, in one canonical form.

A relation of arity ``k >= 2`` over object ids is a trie whose edges are object sets
(:mod:`services.pddl.objectsets` bitsets)::

    R = X_1 x R_1  |  X_2 x R_2  |  ...

The ``X_g`` are pairwise disjoint, nonempty sets of first arguments and the ``R_g`` are
distinct, nonempty relations of arity ``k - 1`` in the same form; a relation of arity 1
is one bitset, of arity 0 a bool (``{()}`` or empty). Each first argument sits in the
group of exactly its residual relation, so the form is canonical: equal relations have
equal tries, which therefore hash and compare by value. Products stay products: 2,000
flowers that may each stand in any of 1,500 vases are one group, whatever the order in
which their atoms were derived.

The root-to-leaf paths of the trie are its *boxes*: tuples of one object set per
argument, pairwise disjoint, whose products together make up the relation.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from itertools import product
from operator import itemgetter
from typing import TypeAlias

import numpy as np

from services.pddl.objectsets import Bits, from_ids, ids_array, members

Box: TypeAlias = tuple[Bits, ...]
"""One object set per argument; it stands for their cross product."""

Groups: TypeAlias = "tuple[tuple[Bits, Node], ...]"
"""A trie of arity ``k >= 2``: ``((X, child), ...)``, children of arity ``k - 1``."""

Node: TypeAlias = "bool | Bits | Groups"
"""A trie of some arity: bool (arity 0), bitset (1), or :data:`Groups` (2 and more). The
type of a node tells a leaf from groups; only the arity tells a bool from a bitset."""

_PAIRS_BY_NUMPY = 4096
"""Above this many group pairs, overlapping groups are found through id -> group maps."""

_ITEMS_BY_NUMPY = 16
"""Above this many overlapping sets, blocks are refined through an id -> block map."""


class Factorised:
    """An immutable relation of fixed arity over object ids, stored as a canonical trie."""

    __slots__ = ("_boxes", "_node", "arity")

    def __init__(self, arity: int, node: Node) -> None:
        """Wrap a canonical ``node``; use the ``from_*`` constructors to build one."""
        self.arity = arity
        self._node = node
        self._boxes: tuple[Box, ...] | None = None

    @classmethod
    def empty(cls, arity: int) -> Factorised:
        return cls(arity, _EMPTY[min(arity, 2)])

    @classmethod
    def from_boxes(cls, arity: int, boxes: Iterable[Box]) -> Factorised:
        """The union of the boxes' products (boxes may overlap; empty sets are allowed)."""
        nodes = [_box_node(box) for box in boxes if all(box)]
        return cls(arity, _union_all(arity, nodes))

    @classmethod
    def from_tuples(cls, arity: int, tuples: Iterable[tuple[int, ...]]) -> Factorised:
        return cls(arity, _from_tuples(arity, list(tuples)))

    def __bool__(self) -> bool:
        return bool(self._node)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Factorised):
            return NotImplemented
        return self.arity == other.arity and self._node == other._node

    def __hash__(self) -> int:
        return hash((self.arity, self._node))

    def __repr__(self) -> str:
        return f"Factorised({self.arity}, {list(self.boxes())!r})"

    def count(self) -> int:
        """The number of tuples, computed from the products."""
        return _count(self._node)

    def boxes(self) -> tuple[Box, ...]:
        """The disjoint boxes that make up the relation (computed once)."""
        if self._boxes is None:
            self._boxes = tuple(_boxes(self.arity, self._node))
        return self._boxes

    def contains(self, ids: Sequence[int]) -> bool:
        """Whether the tuple ``ids`` (one id per argument) is in the relation."""
        node = self._node
        for object_id in ids[:-1]:
            if not isinstance(node, tuple):
                raise _arity_error(self.arity, ids)
            for objects, child in node:
                if objects >> object_id & 1:
                    node = child
                    break
            else:
                return False
        if not ids:
            if self.arity:
                raise _arity_error(self.arity, ids)
            return bool(node)
        if isinstance(node, tuple):
            raise _arity_error(self.arity, ids)
        return bool(node >> ids[-1] & 1)

    def tuples(self) -> Iterator[tuple[int, ...]]:
        """Every tuple, box by box (this expands the products: for tests and small worlds)."""
        for box in self.boxes():
            yield from product(*(list(members(objects)) for objects in box))

    def union(self, other: Factorised) -> Factorised:
        if other.arity != self.arity:
            raise _combination_error(self, other)
        return Factorised(self.arity, _union(self.arity, self._node, other._node))

    def difference(self, other: Factorised) -> Factorised:
        if other.arity != self.arity:
            raise _combination_error(self, other)
        return Factorised(self.arity, _difference(self.arity, self._node, other._node))


_EMPTY: tuple[Node, Node, Node] = (False, 0, ())


def _arity_error(arity: int, ids: Sequence[int]) -> ValueError:
    return ValueError(f"a relation of arity {arity} holds no {len(ids)}-tuple {tuple(ids)!r}")


def _combination_error(a: Factorised, b: Factorised) -> ValueError:
    return ValueError(f"relations of arity {a.arity} and {b.arity} do not combine")


def _mixed_arities(a: Node, b: Node) -> TypeError:
    """Tries of one arity are all leaves or all groups; these two are not."""
    return TypeError(f"tries of different arities: a {type(a).__name__} and a {type(b).__name__}")


def _box_node(box: Box) -> Node:
    """The trie of a single box."""
    if not box:
        return True
    node: Node = box[-1]
    for objects in reversed(box[:-1]):
        node = ((objects, node),)
    return node


def _count(node: Node) -> int:
    if isinstance(node, tuple):
        return sum(objects.bit_count() * _count(child) for objects, child in node)
    return node.bit_count()  # of a bool (arity 0) too: 1 for True, 0 for False


def _boxes(arity: int, node: Node) -> Iterator[Box]:
    if isinstance(node, tuple):
        for objects, child in node:
            for rest in _boxes(arity - 1, child):
                yield (objects, *rest)
    elif node:
        yield () if arity == 0 else (node,)


def _groups(pieces: Iterable[tuple[Bits, Node]]) -> Groups:
    """The canonical node of disjoint ``(objects, child)`` pieces: equal children merged."""
    merged: dict[Node, Bits] = {}
    for objects, child in pieces:
        merged[child] = merged.get(child, 0) | objects
    return tuple(sorted(((objects, child) for child, objects in merged.items()), key=_FIRST))


_FIRST = itemgetter(0)


def _from_tuples(arity: int, tuples: list[tuple[int, ...]]) -> Node:
    if arity == 0:
        return bool(tuples)
    if arity == 1:
        return from_ids(t[0] for t in tuples)
    rests: dict[int, list[tuple[int, ...]]] = {}
    for t in tuples:
        rests.setdefault(t[0], []).append(t[1:])
    firsts: dict[Node, list[int]] = {}
    for first, rest in rests.items():
        firsts.setdefault(_from_tuples(arity - 1, rest), []).append(first)
    return _groups((from_ids(ids), child) for child, ids in firsts.items())


def _union(arity: int, a: Node, b: Node) -> Node:
    if not isinstance(a, tuple):
        if isinstance(b, tuple):
            raise _mixed_arities(a, b)
        return a or b if arity == 0 else a | b
    if not isinstance(b, tuple):
        raise _mixed_arities(a, b)
    if not a or not b:
        return a or b
    pieces: list[tuple[Bits, Node]] = []
    for i, others in enumerate(_overlaps(a, b)):
        objects, child = a[i]
        for j in others:
            common = objects & b[j][0]
            pieces.append((common, _union(arity - 1, child, b[j][1])))
            objects ^= common
        if objects:
            pieces.append((objects, child))
    covered = _cover(a)
    pieces += [(objects & ~covered, child) for objects, child in b if objects & ~covered]
    return _groups(pieces)


def _difference(arity: int, a: Node, b: Node) -> Node:
    if not isinstance(a, tuple):
        if isinstance(b, tuple):
            raise _mixed_arities(a, b)
        return a and not b if arity == 0 else a & ~b
    if not isinstance(b, tuple):
        raise _mixed_arities(a, b)
    if not a or not b:
        return a
    pieces: list[tuple[Bits, Node]] = []
    for i, others in enumerate(_overlaps(a, b)):
        objects, child = a[i]
        for j in others:
            common = objects & b[j][0]
            rest = _difference(arity - 1, child, b[j][1])
            if rest:
                pieces.append((common, rest))
            objects ^= common
        if objects:
            pieces.append((objects, child))
    return _groups(pieces)


def _union_all(arity: int, nodes: list[Node]) -> Node:
    """The union of many tries: their groups are refined into disjoint blocks of first
    arguments, each with the union of the children that cover it."""
    if arity == 0:
        return any(nodes)
    if arity == 1:
        bits = 0
        for node in nodes:
            if isinstance(node, tuple):
                raise _mixed_arities(bits, node)
            bits |= node
        return bits
    if len(nodes) == 1:
        return nodes[0]
    by_child: dict[Node, Bits] = {}
    for node in nodes:
        if not isinstance(node, tuple):
            raise _mixed_arities(nodes[0], node)
        for objects, child in node:
            by_child[child] = by_child.get(child, 0) | objects
    by_objects: dict[Bits, list[Node]] = {}
    for child, objects in by_child.items():
        by_objects.setdefault(objects, []).append(child)
    return _groups(
        (objects, children[0] if len(children) == 1 else _union_all(arity - 1, children))
        for objects, children in _refine(list(by_objects.items()))
    )


def _refine(items: list[tuple[Bits, list[Node]]]) -> list[tuple[Bits, list[Node]]]:
    """Disjoint blocks covering the union of the items' object sets, each block with the
    children of every item whose set contains it."""
    covered, total = 0, 0
    for objects, _ in items:
        covered |= objects
        total += objects.bit_count()
    if total == covered.bit_count():
        return items  # already disjoint
    if len(items) > _ITEMS_BY_NUMPY:
        return _refine_by_labels(items, covered)
    blocks: list[tuple[Bits, list[Node]]] = []
    covered = 0
    for objects, children in items:
        if objects & covered:
            refined = []
            for block, block_children in blocks:
                common = block & objects
                if common:
                    refined.append((common, block_children + children))
                    if common != block:
                        refined.append((block ^ common, block_children))
                else:
                    refined.append((block, block_children))
            blocks = refined
            objects &= ~covered
        covered |= objects
        if objects:
            blocks.append((objects, children))
    return blocks


def _refine_by_labels(
    items: list[tuple[Bits, list[Node]]], covered: Bits
) -> list[tuple[Bits, list[Node]]]:
    """:func:`_refine` for many items: each object carries the label of its block, and
    item ``i`` splits every block it meets, so a label stands for the items that hold its
    objects (``origin``: the label it was split from, and ``i``)."""
    label = np.full(covered.bit_length(), -1, np.int64)
    origin: list[tuple[int, int]] = []
    for i, (objects, _) in enumerate(items):
        ids = ids_array(objects)
        split_from, new = np.unique(label[ids], return_inverse=True)
        label[ids] = len(origin) + new
        origin += [(previous, i) for previous in split_from.tolist()]
    ids = ids_array(covered)
    order = np.argsort(label[ids], kind="stable")
    ids, labels = ids[order], label[ids][order]
    starts = [0, *(np.flatnonzero(np.diff(labels)) + 1).tolist()]
    blocks: list[tuple[Bits, list[Node]]] = []
    for start, end in zip(starts, [*starts[1:], len(ids)], strict=True):
        children: list[Node] = []
        current = int(labels[start])
        while current != -1:
            current, i = origin[current]
            children += items[i][1]
        blocks.append((from_ids(ids[start:end].tolist()), children))
    return blocks


def _cover(node: Groups) -> Bits:
    bits = 0
    for objects, _ in node:
        bits |= objects
    return bits


def _overlaps(a: Groups, b: Groups) -> list[list[int]]:
    """For each group of ``a``, the indexes of the groups of ``b`` it shares objects with."""
    covered = _cover(b)
    if len(a) * len(b) <= _PAIRS_BY_NUMPY:
        return [
            [j for j, (other, _) in enumerate(b) if objects & other] if objects & covered else []
            for objects, _ in a
        ]
    mine = _cover(a)
    length = max(mine.bit_length(), covered.bit_length())
    shared = ids_array(mine & covered)
    codes = np.unique(_owners(a, length)[shared] * len(b) + _owners(b, length)[shared])
    result: list[list[int]] = [[] for _ in a]
    for code in codes.tolist():
        result[code // len(b)].append(code % len(b))
    return result


def _owners(node: Groups, length: int) -> np.ndarray:
    """For each object id below ``length``, the index of the group of ``node`` holding it
    (0 where none does)."""
    owner = np.zeros(length, np.int64)
    for j, (objects, _) in enumerate(node):
        if objects.bit_count() < 4:
            for i in members(objects):
                owner[i] = j
        else:
            owner[ids_array(objects)] = j
    return owner
