"""Relational operations on boxes, without expanding their products.

A box is a tuple of object sets, one per variable (see :mod:`services.pddl.factorised`);
it stands for the cross product of its sets. A list of boxes stands for the union of
their products; the lists here may overlap, and
:meth:`~services.pddl.factorised.Factorised.from_boxes` makes them canonical again.

* :func:`match` selects the boxes of an atom pattern: a constant's set must hold it, a
  repeated variable takes the intersection of its sets, a type cuts a variable's set.
* :func:`join` pairs the boxes of two sides whose sets of every shared variable
  intersect; a variable that only one side binds stays a whole set.
* :func:`place` lays boxes out as an atom's arguments; a variable repeated there is the
  one place where a product must be split, value by value (a diagonal is no product).
* A static test cuts boxes into the few boxes that avoid the forbidden values:
  :class:`Distinct` one box into one box per value its two sets share, :class:`Absent`
  the boxes that agree on the other variables together, by a difference of relations.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from services.pddl.factorised import Box, Factorised
from services.pddl.model import is_variable
from services.pddl.objectsets import Bits, ObjectIndex, members

Term = str | int
"""A variable name, or the id of an object."""


def terms_of(terms: Iterable[str], index: ObjectIndex) -> tuple[Term, ...]:
    """PDDL terms with each object name replaced by its id."""
    return tuple(t if is_variable(t) else index.id(t) for t in terms)


_PAIRS_BY_INDEX = 1024
"""Above this many box pairs, a join looks up the boxes of one side by a shared value."""


@dataclass(frozen=True, slots=True)
class Distinct:
    """The values of two terms differ; at least one of them is a variable."""

    left: Term
    right: Term

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(t for t in (self.left, self.right) if isinstance(t, str))

    def cut(self, boxes: Sequence[Box], names: Sequence[str]) -> list[Box]:
        """The tuples of ``boxes`` (over ``names``) with distinct values, as boxes."""
        if isinstance(self.right, int):
            return _without(boxes, names.index(self.left), self.right)
        if isinstance(self.left, int):
            return _without(boxes, names.index(self.right), self.left)
        i, j = names.index(self.left), names.index(self.right)
        pieces = []
        for box in boxes:
            common = box[i] & box[j]
            if not common:
                pieces.append(box)
                continue
            pieces += [
                _with(box, {i: box[i] ^ common}),
                _with(box, {i: common, j: box[j] ^ common}),
            ]
            pieces += [_with(box, {i: 1 << c, j: common ^ (1 << c)}) for c in members(common)]
        return [piece for piece in pieces if all(piece)]


@dataclass(frozen=True, slots=True)
class Absent:
    """The values of ``variables`` form no tuple of ``forbidden`` (an atom of a static
    predicate, matched against its initial atoms)."""

    variables: tuple[str, ...]
    forbidden: Factorised

    def cut(self, boxes: Sequence[Box], names: Sequence[str]) -> list[Box]:
        """Boxes that agree outside the tested variables are cut together: their tested
        sets become one relation, less the forbidden one."""
        tested = [names.index(v) for v in self.variables]
        others = [i for i in range(len(names)) if i not in tested]
        groups: dict[Box, list[Box]] = {}
        for box in boxes:
            key = tuple(box[i] for i in others)
            groups.setdefault(key, []).append(tuple(box[i] for i in tested))
        pieces = []
        for rest, parts in groups.items():
            allowed = Factorised.from_boxes(len(tested), parts).difference(self.forbidden)
            for part in allowed.boxes():
                piece = [0] * len(names)
                for i, objects in zip(tested, part, strict=True):
                    piece[i] = objects
                for i, objects in zip(others, rest, strict=True):
                    piece[i] = objects
                pieces.append(tuple(piece))
        return pieces


Test = Distinct | Absent


def _without(boxes: Sequence[Box], i: int, constant: int) -> list[Box]:
    """The boxes with object ``constant`` taken out of set ``i`` (those left nonempty)."""
    kept = [_with(box, {i: box[i] & ~(1 << constant)}) for box in boxes]
    return [box for box in kept if box[i]]


def cut(boxes: Iterable[Box], names: Sequence[str], tests: Sequence[Test]) -> list[Box]:
    """The parts of ``boxes`` (over ``names``) that pass every test."""
    boxes = list(boxes)
    for test in tests:
        boxes = test.cut(boxes, names)
    return boxes


def match(boxes: Iterable[Box], terms: Sequence[Term], allowed: Mapping[str, Bits]) -> list[Box]:
    """The boxes of an atom pattern's matches, over its distinct variables in order of
    first occurrence: a constant's set must hold it, a repeated variable takes the
    intersection of its sets, and a variable in ``allowed`` is cut down to those objects."""
    variables = list(dict.fromkeys(t for t in terms if isinstance(t, str)))
    at = [[i for i, t in enumerate(terms) if t == v] for v in variables]
    constants = [(i, t) for i, t in enumerate(terms) if isinstance(t, int)]
    cuts = [allowed.get(v) for v in variables]
    out = []
    for box in boxes:
        if any(not box[i] >> c & 1 for i, c in constants):
            continue
        sets = []
        for positions, allowed_here in zip(at, cuts, strict=True):
            objects = box[positions[0]]
            for p in positions[1:]:
                objects &= box[p]
            if allowed_here is not None:
                objects &= allowed_here
            if not objects:
                break
            sets.append(objects)
        else:
            out.append(tuple(sets))
    return out


def place(boxes: Iterable[Box], names: Sequence[str], template: Sequence[Term]) -> list[Box]:
    """Boxes over ``template``: a variable's set, a constant's singleton; a variable that
    occurs twice takes one value at a time."""
    where = [names.index(t) if isinstance(t, str) else None for t in template]
    singletons = [0 if isinstance(t, str) else 1 << t for t in template]
    repeated = [
        [k for k, t in enumerate(template) if t == v]
        for v in dict.fromkeys(t for t in template if isinstance(t, str))
        if template.count(v) > 1
    ]
    out: list[Box] = []
    for box in boxes:
        placed = [box[w] if w is not None else s for w, s in zip(where, singletons, strict=True)]
        pending = [placed]
        for positions in repeated:
            pending = [
                [1 << c if k in positions else objects for k, objects in enumerate(p)]
                for p in pending
                for c in members(p[positions[0]])
            ]
        out += map(tuple, pending)
    return out


def join(
    left: Sequence[Box],
    left_vars: Sequence[str],
    right: Sequence[Box],
    right_vars: Sequence[str],
    keep: Sequence[str],
    tests: Sequence[Test] = (),
) -> list[Box]:
    """The join of two box lists over distinct variables, projected on ``keep`` (whose
    variables a test needs must be among them) and cut by ``tests``."""
    shared = [v for v in left_vars if v in right_vars]
    left_cols = list(
        dict.fromkeys([left_vars.index(v) for v in (*shared, *keep) if v in left_vars])
    )
    right_cols = [right_vars.index(v) for v in shared]
    right_cols += [right_vars.index(v) for v in keep if v not in left_vars]
    # Project first: boxes that differ only in dropped variables pair up once.
    left = list(dict.fromkeys(tuple(box[c] for c in left_cols) for box in left))
    right = list(dict.fromkeys(tuple(box[c] for c in right_cols) for box in right))
    width = len(shared)
    out = []
    for a, b in _pairs(left, right, width):
        common = tuple(x & y for x, y in zip(a[:width], b[:width], strict=True))
        if all(common):
            out.append((*common, *a[width:], *b[width:]))
    names = [*shared, *(left_vars[c] for c in left_cols[width:])]
    names += [right_vars[c] for c in right_cols[width:]]
    boxes = cut(out, names, tests)
    if names == list(keep):
        return boxes
    order = [names.index(v) for v in keep]
    return [tuple(box[i] for i in order) for box in boxes]


def _pairs(left: Sequence[Box], right: Sequence[Box], width: int) -> Iterable[tuple[Box, Box]]:
    """Candidate pairs of boxes: all of them, or, for large sides joined on a variable,
    the pairs whose first shared sets could intersect (looked up by value for the boxes
    whose set there is a single object)."""
    if width == 0 or len(left) * len(right) <= _PAIRS_BY_INDEX:
        return ((a, b) for a in left for b in right)
    probes, indexed, swapped = (
        (left, right, False) if len(left) <= len(right) else (right, left, True)
    )
    single: dict[int, list[Box]] = {}
    wide: list[Box] = []
    for box in indexed:
        if box[0].bit_count() == 1:
            single.setdefault(box[0].bit_length() - 1, []).append(box)
        else:
            wide.append(box)
    pairs = []
    for probe in probes:
        objects = probe[0]
        if objects.bit_count() <= len(single):
            found = [b for c in members(objects) for b in single.get(c, ())]
        else:
            found = [b for c, bs in single.items() if objects >> c & 1 for b in bs]
        found += [b for b in wide if objects & b[0]]
        pairs += [(b, probe) if swapped else (probe, b) for b in found]
    return pairs


def _with(box: Box, changes: Mapping[int, Bits]) -> Box:
    return tuple(changes.get(i, objects) for i, objects in enumerate(box))
