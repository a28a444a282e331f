"""An index of one world state for referring to objects: built once, then only counted.

Objects are numbered ``0 .. n-1`` in sorted name order, and every set of objects is a
read-only boolean mask of length ``n`` (:class:`ObjectSet` wraps one). A state holds
facts ``(symbol a0 ... ak-1)``; an object fluent value is a fact with the value appended
(``(position cup1) = shelf1`` is ``("position", ("cup1", "shelf1"))``).

Features
    A :class:`Feature` is a symbol with one argument position singled out: the object
    referred to stands there, the other arguments form the feature's *value*. So
    ``position`` gives two features: ``position@0`` (the value of a cup is the base it
    stands on) and ``position@1`` (the value of a base is each thing standing on it).
    A feature is stored as two parallel arrays, one row per fact: the object at the
    position and the code of its value. Partitioning a candidate set by a feature is then a
    ``bincount`` over the rows whose object is a candidate, never a scan per value.

Edge cases
    Facts naming objects the problem does not declare are ignored (a state may carry
    facts about objects the menu cannot show). Nullary facts have no position and give no
    feature. A feature is *functional* when no object has two values (every object fluent
    read from its subject positions); partitions by functional features are disjoint.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from services.pddl.model import Domain, Problem, State

Mask = np.ndarray


def _frozen_mask(mask: np.ndarray) -> Mask:
    mask = np.asarray(mask, dtype=bool)
    mask.setflags(write=False)
    return mask


@dataclass(frozen=True, eq=False)
class ObjectSet:
    """An immutable set of objects of one :class:`World`, as a boolean mask.

    Equality and hashing are by membership, so sets from one world can be dictionary
    keys (the optimal-menu search memoises on them).
    """

    world: World
    mask: Mask

    def __len__(self) -> int:
        return int(np.count_nonzero(self.mask))

    def __bool__(self) -> bool:
        return bool(self.mask.any())

    def __contains__(self, name: object) -> bool:
        index = self.world.index.get(name) if isinstance(name, str) else None
        return index is not None and bool(self.mask[index])

    def __and__(self, other: ObjectSet) -> ObjectSet:
        return ObjectSet(self.world, _frozen_mask(self.mask & other.mask))

    def __or__(self, other: ObjectSet) -> ObjectSet:
        return ObjectSet(self.world, _frozen_mask(self.mask | other.mask))

    def __sub__(self, other: ObjectSet) -> ObjectSet:
        return ObjectSet(self.world, _frozen_mask(self.mask & ~other.mask))

    def __le__(self, other: ObjectSet) -> bool:
        return not bool((self.mask & ~other.mask).any())

    @cached_property
    def key(self) -> bytes:
        """A compact byte string equal for equal sets (packed bits)."""
        return np.packbits(self.mask).tobytes()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ObjectSet) and self.key == other.key

    def __hash__(self) -> int:
        return hash(self.key)

    def indices(self) -> np.ndarray:
        return np.flatnonzero(self.mask)

    def names(self) -> tuple[str, ...]:
        """Member names in sorted order."""
        names = self.world.names
        return tuple(names[i] for i in self.indices())

    def first(self) -> str:
        """The alphabetically first member (raises ValueError if empty)."""
        hits = np.flatnonzero(self.mask)
        if hits.size == 0:
            raise ValueError("empty object set has no first member")
        return self.world.names[int(hits[0])]

    def __repr__(self) -> str:
        shown = self.names()
        return f"ObjectSet({list(shown[:6])}{'...' if len(shown) > 6 else ''})"


@dataclass(frozen=True, slots=True)
class Feature:
    """A symbol (predicate or function) with the referred-to object at ``position``."""

    symbol: str
    position: int

    def __str__(self) -> str:
        return f"{self.symbol}@{self.position}"


@dataclass(frozen=True, eq=False)
class FeatureIndex:
    """The rows of one feature: ``subjects[r]`` has value ``values[codes[r]]``.

    ``values`` holds the other arguments of each fact in their original order (the
    position of the object removed), sorted, so codes are deterministic.
    """

    feature: Feature
    arity: int
    subjects: np.ndarray
    codes: np.ndarray
    values: tuple[tuple[str, ...], ...]
    functional: bool
    holders: Mask

    def value_code(self, value: tuple[str, ...]) -> int | None:
        return self._code_of.get(value)

    @cached_property
    def _code_of(self) -> dict[tuple[str, ...], int]:
        return {value: code for code, value in enumerate(self.values)}

    def counts(self, candidates: Mask) -> np.ndarray:
        """How many candidates have each value (an object counts once per value)."""
        rows = candidates[self.subjects]
        return np.bincount(self.codes[rows], minlength=len(self.values))

    def having(self, code: int, candidates: Mask | None = None) -> Mask:
        """The objects with value ``code`` (restricted to ``candidates`` if given)."""
        mask = np.zeros(self.holders.shape, dtype=bool)
        mask[self.subjects[self.codes == code]] = True
        if candidates is not None:
            mask &= candidates
        return mask

    def having_any(self, codes: np.ndarray) -> Mask:
        """The objects with at least one value whose code is selected in bool ``codes``."""
        mask = np.zeros(self.holders.shape, dtype=bool)
        mask[self.subjects[codes[self.codes]]] = True
        return mask

    def values_of(self, obj: int) -> tuple[tuple[str, ...], ...]:
        """The values of one object, sorted."""
        return tuple(self.values[c] for c in sorted(self.codes[self.subjects == obj]))

    def value_objects(self, index: Mapping[str, int]) -> np.ndarray:
        """For binary features: the object index of each value code, -1 for a value the
        world does not know (built once)."""
        cached = self.__dict__.get("_value_objects")
        if cached is None:
            cached = np.array(
                [index.get(v[0], -1) if len(v) == 1 else -1 for v in self.values], dtype=np.int64
            ).reshape(len(self.values))
            cached.setflags(write=False)
            self.__dict__["_value_objects"] = cached
        return cached

    def signatures(self, candidates: Mask) -> np.ndarray:
        """A hash of each candidate's set of values (0 for none), for telling apart the
        objects a non-functional feature distinguishes. Equal sets hash equal; distinct
        sets collide with probability about 2**-64 per pair (fixed weights: every run
        gives the same hashes)."""
        weights: np.ndarray | None = self.__dict__.get("_weights")
        if weights is None:
            generator = np.random.default_rng(len(self.values))
            weights = generator.integers(1, 2**63, size=len(self.values), dtype=np.uint64)
            self.__dict__["_weights"] = weights
        rows = candidates[self.subjects]
        hashes = np.zeros(self.holders.shape, dtype=np.uint64)
        np.add.at(hashes, self.subjects[rows], weights[self.codes[rows]])
        signatures: np.ndarray = hashes[candidates]
        return signatures

    @cached_property
    def single_value(self) -> np.ndarray:
        """For functional features: code per object, -1 where the object has none."""
        table = np.full(self.holders.shape, -1, dtype=np.int64)
        table[self.subjects] = self.codes
        return table


class World:
    """The objects, types and facts of one state, indexed for menus and references.

    ``domain`` supplies the type hierarchy and which symbols are functions; ``objects``
    maps every object (constants included) to its declared type. A world never changes;
    a new state is a new world (see :func:`world_for`).
    """

    def __init__(self, domain: Domain, objects: Mapping[str, str], state: State) -> None:
        self.domain = domain
        self.state = state
        self.names: tuple[str, ...] = tuple(sorted(objects))
        self.index: dict[str, int] = {name: i for i, name in enumerate(self.names)}
        self.declared_type: dict[str, str] = dict(objects)
        self.size = len(self.names)
        self._build_types()
        self.features: dict[Feature, FeatureIndex] = self._build_features(state)

    # --- types -------------------------------------------------------------------------

    def _build_types(self) -> None:
        domain = self.domain
        self.type_names: tuple[str, ...] = tuple(sorted(domain.types))
        self.children: dict[str, tuple[str, ...]] = {t: () for t in self.type_names}
        for name in self.type_names:
            for parent in domain.types[name].parents:
                self.children[parent] = (*self.children[parent], name)
        members: dict[str, np.ndarray] = {
            t: np.zeros(self.size, dtype=bool) for t in self.type_names
        }
        for i, name in enumerate(self.names):
            for ancestor in domain.ancestors(self.declared_type[name]):
                members[ancestor][i] = True
        self._type_masks = {t: _frozen_mask(m) for t, m in members.items()}
        # Rows: declared types; columns: all types; True where row type is a subtype.
        self._declared_types = tuple(sorted(set(self.declared_type.values())))
        code_of = {t: i for i, t in enumerate(self._declared_types)}
        self._declared_code = np.array(
            [code_of[self.declared_type[n]] for n in self.names], dtype=np.int64
        )
        self._subtype_matrix = np.array(
            [
                [column in domain.ancestors(row) for column in self.type_names]
                for row in self._declared_types
            ],
            dtype=np.int64,
        ).reshape(len(self._declared_types), len(self.type_names))

    def type_mask(self, type_name: str) -> Mask:
        """The objects of ``type_name`` or any subtype of it."""
        return self._type_masks[type_name]

    def type_counts(self, candidates: Mask) -> dict[str, int]:
        """How many candidates each type holds (every type, zero counts included)."""
        per_declared = np.bincount(
            self._declared_code[candidates], minlength=len(self._declared_types)
        )
        totals = per_declared @ self._subtype_matrix
        return {t: int(c) for t, c in zip(self.type_names, totals, strict=True)}

    def type_size(self, type_name: str) -> int:
        return int(np.count_nonzero(self._type_masks[type_name]))

    def most_specific_type(self, candidates: Mask) -> str:
        """The most specific type holding every candidate.

        Among the types that hold all candidates, those without a proper subtype that also
        holds all are minimal; with several parents there can be more than one, and the
        one with the fewest objects in the world wins (then the name), so the choice never
        depends on declaration order. An empty set gets ``object``.
        """
        total = int(np.count_nonzero(candidates))
        counts = self.type_counts(candidates)
        full = [t for t in self.type_names if counts[t] == total]
        full_set = set(full)
        minimal = [
            t for t in full if not any(d in full_set and d != t for d in self._descendants(t))
        ]
        return min(minimal, key=lambda t: (self.type_size(t), t))

    def _descendants(self, type_name: str) -> Iterable[str]:
        stack = list(self.children[type_name])
        seen: set[str] = set()
        while stack:
            t = stack.pop()
            if t not in seen:
                seen.add(t)
                yield t
                stack.extend(self.children[t])

    # --- facts -------------------------------------------------------------------------

    def _build_features(self, state: State) -> dict[Feature, FeatureIndex]:
        rows: dict[str, list[tuple[str, ...]]] = {}
        for fact in state:
            rows.setdefault(fact.predicate, []).append(fact.args)
        index = self.index
        features: dict[Feature, FeatureIndex] = {}
        for symbol in sorted(rows):
            known = [args for args in rows[symbol] if args and all(a in index for a in args)]
            if not known:
                continue
            arity = len(known[0])
            table = np.array([[index[a] for a in args] for args in known], dtype=np.int64)
            table = table.reshape(len(known), arity)
            for position in range(arity):
                features[Feature(symbol, position)] = self._feature(symbol, position, table)
        return features

    def _feature(self, symbol: str, position: int, table: np.ndarray) -> FeatureIndex:
        """One feature from the facts of its symbol (one row of object indices each).

        Object indices follow sorted names, so sorting value tuples of indices sorts them
        by name too: codes are deterministic.
        """
        subjects = table[:, position]
        rest = np.delete(table, position, axis=1)
        if rest.shape[1] == 0:
            unique = np.zeros((1, 0), dtype=np.int64)
            codes = np.zeros(len(subjects), dtype=np.int64)
        else:
            unique, codes = np.unique(rest, axis=0, return_inverse=True)
            codes = codes.reshape(-1)
        names = self.names
        values = tuple(tuple(names[i] for i in row) for row in unique.tolist())
        order = np.lexsort((codes, subjects))
        subjects, codes = subjects[order].copy(), codes[order].astype(np.int64)
        holders = np.zeros(self.size, dtype=bool)
        holders[subjects] = True
        functional = bool(np.unique(subjects).size == subjects.size)
        for array in (subjects, codes):
            array.setflags(write=False)
        return FeatureIndex(
            Feature(symbol, position),
            table.shape[1],
            subjects,
            codes,
            values,
            functional,
            _frozen_mask(holders),
        )

    def is_function(self, symbol: str) -> bool:
        return self.domain.is_function(symbol)

    # --- sets --------------------------------------------------------------------------

    def objects(self, names: Iterable[str]) -> ObjectSet:
        """The set of the named objects; names the world does not know are ignored."""
        mask = np.zeros(self.size, dtype=bool)
        for name in names:
            i = self.index.get(name)
            if i is not None:
                mask[i] = True
        return ObjectSet(self, _frozen_mask(mask))

    def of_type(self, type_name: str) -> ObjectSet:
        return ObjectSet(self, self._type_masks[type_name])

    def wrap(self, mask: Mask) -> ObjectSet:
        return ObjectSet(self, _frozen_mask(mask))

    @cached_property
    def everything(self) -> ObjectSet:
        return ObjectSet(self, _frozen_mask(np.ones(self.size, dtype=bool)))

    @cached_property
    def nothing(self) -> ObjectSet:
        return ObjectSet(self, _frozen_mask(np.zeros(self.size, dtype=bool)))


def world_for(problem: Problem, state: State | None = None) -> World:
    """The world of ``state`` (default: the problem's initial state)."""
    return World(problem.domain, problem.all_objects(), problem.init if state is None else state)
