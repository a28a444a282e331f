"""Partitions of a candidate set, and the information-content score that picks one.

A partition of candidates ``C`` splits them by one building block of references:

- **type**: the children of the most specific type ``T`` holding all of ``C``; objects of
  ``T`` in no child go to ``other``;
- **identity**: one entry per individually named candidate; unnamed ones go to ``other``;
- **relation** (feature ``symbol@position``): one entry per value the candidates have;
  candidates without the feature go to ``other`` (an object with several values, through
  a non-functional predicate, is in several entries);
- **nested** (functional feature ``symbol@position`` grouped by an attribute of its value
  object): ``position(x, y) ∧ vase(y)`` or ``position(x, y) ∧ colored(y, red)``; offered
  only when the plain relation partition has too many entries to show, and only when
  it forms at least two groups.

An entry equal to the whole of ``C`` refines nothing and is dropped; a partition needs at
least two non-empty parts (``other`` counts) to be offered.

Score
    ``weight * H`` where ``H = -Σ p_i log2 p_i`` over the parts (``other`` included) and
    ``p_i = |part_i| / |C|``. For a non-functional feature, whose entries may overlap,
    the parts are the classes of candidates with the same *set* of values (so ``H``
    measures what the feature tells apart, not how often objects are listed), and an
    entry with the same objects as an earlier one is not shown. Weights come from the vocabulary (:class:`Weights`): the
    identity weight, the type weight, the symbol's relation weight, times ``nested`` for
    nested partitions. Partitions with more entries than ``max_entries`` are not offered,
    unless no partition fits, then the one with the fewest entries is (a long menu beats
    no way to tell objects apart); ``other`` counts as an entry. Ties go to fewer entries, then to the kind order
    (identity, type, relation, nested), then to the feature name: nothing depends on set
    iteration order.

Scoring needs only counts (a ``bincount`` per feature); :func:`materialize` builds the
entry sets for the one partition shown.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property

import numpy as np

from services.goals.references import (
    AbsentAtom,
    Atom,
    IdentityAtom,
    NestedTerm,
    NotAtom,
    ObjectTerm,
    Reference,
    RelationAtom,
    TypeAtom,
)
from services.goals.vocabulary import Vocabulary
from services.goals.world import Feature, FeatureIndex, Mask, World


class Kind(IntEnum):
    """Partition kinds, in tie-breaking order."""

    IDENTITY = 0
    TYPE = 1
    RELATION = 2
    NESTED = 3


@dataclass(frozen=True, slots=True)
class Option:
    """A partition that could be offered: its identity, part sizes and score."""

    kind: Kind
    key: str
    sizes: tuple[int, ...]
    other: int
    score: float
    # How to rebuild the entries: the feature, or the type, and for nested the inner key.
    feature: Feature | None = None
    type_name: str | None = None
    inner: str | None = None

    @property
    def entry_count(self) -> int:
        """Menu lines the partition needs: its entries plus ``other`` if non-empty."""
        return len(self.sizes) + (self.other > 0)

    def rank(self) -> tuple[float, int, int, str]:
        return (-self.score, self.entry_count, int(self.kind), self.key)


@dataclass(frozen=True, slots=True, eq=False)
class Part:
    """One entry of a materialized partition: the atom it adds and its objects."""

    atom: Atom
    mask: Mask

    @property
    def size(self) -> int:
        return int(np.count_nonzero(self.mask))


@dataclass(frozen=True, slots=True, eq=False)
class Partition:
    option: Option
    parts: tuple[Part, ...]
    other_atoms: tuple[Atom, ...]
    other: Mask

    @property
    def has_other(self) -> bool:
        return bool(self.other.any())


def entropy(sizes: tuple[int, ...] | list[int]) -> float:
    """Shannon entropy in bits of the distribution proportional to ``sizes``."""
    total = sum(sizes)
    if total == 0:
        return 0.0
    return -sum((n / total) * math.log2(n / total) for n in sizes if n > 0)


class Partitioner:
    """Computes the partitions of candidate sets in one world under one vocabulary."""

    def __init__(self, world: World, vocabulary: Vocabulary) -> None:
        self.world = world
        self.vocabulary = vocabulary
        self._options: dict[bytes, list[Option]] = {}

    @cached_property
    def named(self) -> Mask:
        """The individually named objects (individual references)."""
        world, vocabulary = self.world, self.vocabulary
        by_type = {
            t: vocabulary.type_is_named(world.domain, t) for t in set(world.declared_type.values())
        }
        mask = np.array(
            [n in vocabulary.objects or by_type[world.declared_type[n]] for n in world.names],
            dtype=bool,
        ).reshape(world.size)
        mask.setflags(write=False)
        return mask

    # --- options -----------------------------------------------------------------------

    def options(self, candidates: Mask) -> list[Option]:
        """Every partition that splits ``candidates``, best first (see module rules).

        Results are cached per candidate set for the life of the partitioner (one world).
        """
        key = np.packbits(candidates).tobytes()
        cached = self._options.get(key)
        if cached is None:
            cached = self._options[key] = self._compute_options(candidates)
        return list(cached)

    def _compute_options(self, candidates: Mask) -> list[Option]:
        total = int(np.count_nonzero(candidates))
        if total < 2:
            return []
        limit = self.vocabulary.max_entries
        found = [self._identity_option(candidates, total), self._type_option(candidates, total)]
        for index in self.world.features.values():
            option = self._relation_option(index, candidates, total)
            found.append(option)
            if (
                option is not None
                and option.entry_count > limit
                and index.functional
                and index.arity == 2
            ):
                found.extend(self._nested_options(index, candidates, total))
        offered = [o for o in found if o is not None]
        fitting = [o for o in offered if o.entry_count <= limit]
        if fitting:
            return sorted(fitting, key=Option.rank)
        return sorted(offered, key=lambda o: (o.entry_count, *o.rank()))[:1]

    def best(self, candidates: Mask) -> Option | None:
        options = self.options(candidates)
        return options[0] if options else None

    def _make(
        self,
        kind: Kind,
        key: str,
        sizes: list[int],
        other: int,
        weight: float,
        classes: list[int] | None = None,
        **how: object,
    ) -> Option | None:
        parts = [n for n in sizes if n > 0]
        if len(parts) + (other > 0) < 2:
            return None
        score = weight * entropy(classes if classes is not None else [*parts, other])
        return Option(kind, key, tuple(parts), other, score, **how)  # type: ignore[arg-type]

    def _identity_option(self, candidates: Mask, total: int) -> Option | None:
        named = int(np.count_nonzero(candidates & self.named))
        return self._make(
            Kind.IDENTITY, "identity", [1] * named, total - named, self.vocabulary.weights.identity
        )

    def _type_option(self, candidates: Mask, total: int) -> Option | None:
        top = self.world.most_specific_type(candidates)
        children = self.world.children[top]
        counts = self.world.type_counts(candidates)
        sizes = [counts[c] for c in children if 0 < counts[c] < total]
        covered = np.zeros(self.world.size, dtype=bool)
        for child in children:
            covered |= self.world.type_mask(child)
        other = int(np.count_nonzero(candidates & ~covered))
        return self._make(
            Kind.TYPE, f"type:{top}", sizes, other, self.vocabulary.weights.type, type_name=top
        )

    def _relation_option(self, index: FeatureIndex, candidates: Mask, total: int) -> Option | None:
        counts = index.counts(candidates)
        sizes = [int(n) for n in counts if 0 < n < total]
        other = int(np.count_nonzero(candidates & ~index.holders))
        weight = self.vocabulary.weights.of_symbol(index.feature.symbol)
        classes = None
        if not index.functional:
            _, counts = np.unique(index.signatures(candidates), return_counts=True)
            if counts.size < 2:
                return None  # every candidate has the same values: nothing told apart
            classes = [int(n) for n in counts]
        return self._make(
            Kind.RELATION, str(index.feature), sizes, other, weight, classes, feature=index.feature
        )

    def _nested_options(
        self, index: FeatureIndex, candidates: Mask, total: int
    ) -> Iterator[Option | None]:
        value_objects = self._value_objects(index)
        if value_objects is None:
            return
        subjects_value = index.single_value[candidates]
        has_value = subjects_value >= 0
        values_of_candidates = value_objects[subjects_value[has_value]]
        weight = (
            self.vocabulary.weights.of_symbol(index.feature.symbol) * self.vocabulary.weights.nested
        )
        for inner, codes, _labels in self._inner_groupings():
            inner_codes = codes[values_of_candidates]
            grouped = inner_codes[inner_codes >= 0]
            sizes = [int(n) for n in np.bincount(grouped) if 0 < n < total]
            if len(sizes) < 2:
                continue  # one group only says "has a value", which `other` already does
            other = total - int(grouped.size)
            yield self._make(
                Kind.NESTED,
                f"{index.feature}/{inner}",
                sizes,
                other,
                weight,
                feature=index.feature,
                inner=inner,
            )

    def _value_objects(self, index: FeatureIndex) -> np.ndarray | None:
        """Object index of each value of a binary feature (None if a value is unknown)."""
        try:
            return np.array([self.world.index[v[0]] for v in index.values], dtype=np.int64)
        except KeyError:
            return None

    def _inner_groupings(self) -> list[tuple[str, np.ndarray, tuple[Atom, ...]]]:
        return self._inner

    @cached_property
    def _inner(self) -> list[tuple[str, np.ndarray, tuple[Atom, ...]]]:
        """Ways to group value objects: by declared type, and by each functional binary
        feature at position 0. Each is (key, code per object or -1, atom per code)."""
        world = self.world
        types = tuple(sorted(set(world.declared_type.values())))
        type_code = {t: i for i, t in enumerate(types)}
        by_type = np.array(
            [type_code[world.declared_type[n]] for n in world.names], dtype=np.int64
        ).reshape(world.size)
        groupings: list[tuple[str, np.ndarray, tuple[Atom, ...]]] = [
            ("type", by_type, tuple(TypeAtom(t) for t in types))
        ]
        for feature, index in world.features.items():
            if feature.position == 0 and index.functional and index.arity == 2:
                atoms = tuple(
                    RelationAtom(feature.symbol, 0, (ObjectTerm(v[0]),)) for v in index.values
                )
                groupings.append((str(feature), index.single_value, atoms))
        return groupings

    # --- materializing -----------------------------------------------------------------

    def materialize(self, option: Option, candidates: Mask) -> Partition:
        """The entries of ``option`` over ``candidates``, in sorted value order."""
        total = int(np.count_nonzero(candidates))
        match option.kind:
            case Kind.IDENTITY:
                members = np.flatnonzero(candidates & self.named)
                parts = []
                for i in members:
                    mask = np.zeros(self.world.size, dtype=bool)
                    mask[i] = True
                    parts.append(Part(IdentityAtom(self.world.names[i]), mask))
                others: tuple[Atom, ...] = tuple(NotAtom(p.atom) for p in parts)  # type: ignore[arg-type]
            case Kind.TYPE:
                assert option.type_name is not None
                parts = [
                    Part(TypeAtom(child), candidates & self.world.type_mask(child))
                    for child in self.world.children[option.type_name]
                ]
                others = tuple(NotAtom(TypeAtom(c)) for c in self.world.children[option.type_name])
            case Kind.RELATION:
                assert option.feature is not None
                index = self.world.features[option.feature]
                counts = index.counts(candidates)
                parts = []
                seen: set[bytes] = set()
                for code in np.flatnonzero(counts):
                    mask = index.having(int(code), candidates)
                    key = np.packbits(mask).tobytes()
                    if key in seen:
                        continue  # same objects as an earlier value: one entry is enough
                    seen.add(key)
                    parts.append(
                        Part(
                            RelationAtom(
                                index.feature.symbol,
                                index.feature.position,
                                tuple(ObjectTerm(a) for a in index.values[code]),
                            ),
                            mask,
                        )
                    )
                others = (AbsentAtom(index.feature.symbol, index.feature.position),)
            case Kind.NESTED:
                parts, others = self._nested_parts(option, candidates)
        parts = [p for p in parts if 0 < p.size < total]
        covered = np.zeros(self.world.size, dtype=bool)
        for part in parts:
            covered |= part.mask
        other = candidates & ~covered
        return Partition(option, tuple(parts), others, other)

    def _nested_parts(
        self, option: Option, candidates: Mask
    ) -> tuple[list[Part], tuple[Atom, ...]]:
        assert option.feature is not None
        index = self.world.features[option.feature]
        value_objects = self._value_objects(index)
        assert value_objects is not None
        _key, codes, atoms = next(g for g in self._inner if g[0] == option.inner)
        per_subject = np.full(self.world.size, -1, dtype=np.int64)
        has_value = index.single_value >= 0
        per_subject[has_value] = codes[value_objects[index.single_value[has_value]]]
        parts = []
        for code in np.unique(per_subject[candidates & (per_subject >= 0)]):
            members = candidates & (per_subject == code)
            inner_atom = atoms[code]
            nested = Reference((inner_atom,))
            if not isinstance(inner_atom, TypeAtom):
                # Name the values' type too ("on a vase on the shelf"): it holds for every
                # value in the group, so the entry still denotes exactly its members.
                values = np.zeros(self.world.size, dtype=bool)
                values[value_objects[index.single_value[members]]] = True
                nested = Reference((TypeAtom(self.world.most_specific_type(values)), inner_atom))
            atom = RelationAtom(index.feature.symbol, index.feature.position, (NestedTerm(nested),))
            parts.append(Part(atom, members))
        return parts, tuple(NotAtom(p.atom) for p in parts)  # type: ignore[arg-type]
