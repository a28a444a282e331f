"""Referring expressions: conjunctions of facts with one free variable ``x``.

A :class:`Reference` denotes the set of objects ``o`` for which the conjunction holds with
``x = o`` in a world; it is *unique* when that set has exactly one member. The building
blocks (atoms) are those of the paper, plus the negations the menu's ``other`` entry needs:

- :class:`IdentityAtom` ``x = water``: an individual reference, an object named by name.
- :class:`TypeAtom` ``cup(x)``: a type-name reference; it holds for every object of the
  type or of a subtype (a type may have several parents).
- :class:`RelationAtom` ``contains(x, water)``: a predicate or object fluent with ``x`` in
  any argument position; every other argument is a :class:`Term`, either an object or a
  nested :class:`Reference` (``position(x, y) ∧ shelf(y) ∧ aligned(y, left)``), or
  :data:`ANY` for "some object". A fluent ``f(a) = v`` is written ``f(a, v)`` (the value
  last), so ``contains(x, water)`` reads the fluent as an attribute of ``x`` and
  ``position(y, x)`` refers to ``x`` as the base something stands on.
- :class:`ActionAtom` ``drop(robot, x, _)``: a macro for the positive effects of an action
  with ``x`` as one of its parameters (see :func:`expand_action`).
- :class:`AbsentAtom` ``¬∃y colored(x, y)`` and :class:`NotAtom` ``¬cup(x)``, ``x ≠ me``:
  the objects an ``other`` entry stands for.

Nested references are existential: ``position(x, y) ∧ shelf(y)`` holds for ``x`` if some
``y`` with ``shelf(y)`` is its position. A relation whose symbol or value the world has no
facts for denotes the empty set; it is not an error (a menu may outlive an object).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from services.goals.world import Feature, FeatureIndex, ObjectSet, World
from services.pddl.model import Action, Add, Assign, Domain, is_variable

_VARIABLES = "xyzuvw"


@dataclass(frozen=True, slots=True)
class ObjectTerm:
    """An argument filled with a known object."""

    name: str


@dataclass(frozen=True, slots=True)
class AnyTerm:
    """An argument any object may fill (an unbound parameter of an action reference)."""


ANY = AnyTerm()


@dataclass(frozen=True, slots=True)
class NestedTerm:
    """An argument filled by whatever object a nested reference denotes."""

    reference: Reference


Term = ObjectTerm | AnyTerm | NestedTerm


@dataclass(frozen=True, slots=True)
class IdentityAtom:
    name: str


@dataclass(frozen=True, slots=True)
class TypeAtom:
    type_name: str


@dataclass(frozen=True, slots=True)
class RelationAtom:
    """``symbol`` holds with ``x`` at ``position``; ``args`` fill the other positions in
    order (so ``len(args)`` is the fact's arity minus one)."""

    symbol: str
    position: int
    args: tuple[Term, ...]

    @property
    def feature(self) -> Feature:
        return Feature(self.symbol, self.position)


@dataclass(frozen=True, slots=True)
class AbsentAtom:
    """No fact of ``symbol`` has ``x`` at ``position``."""

    symbol: str
    position: int


@dataclass(frozen=True, slots=True)
class NotAtom:
    """The negation of a positive atom (type, identity or relation)."""

    atom: IdentityAtom | TypeAtom | RelationAtom


@dataclass(frozen=True, slots=True)
class ActionAtom:
    """``x`` is parameter ``position`` of ``action``; ``args`` fill the other parameters."""

    action: str
    position: int
    args: tuple[Term, ...]


Atom = Union[IdentityAtom, TypeAtom, RelationAtom, AbsentAtom, NotAtom, ActionAtom]  # noqa: UP007


@dataclass(frozen=True, slots=True)
class Reference:
    """A conjunction of atoms over the free variable ``x``; ``()`` is true of everything.

    Atoms keep the order they were added in (it is the order a menu refined them, and the
    order they are read out). Two references with the same atoms in another order denote
    the same objects but are different values.
    """

    atoms: tuple[Atom, ...] = ()

    def and_(self, atom: Atom) -> Reference:
        """This reference with one more atom (an atom already present is not repeated)."""
        if atom in self.atoms:
            return self
        return Reference((*self.atoms, atom))

    def with_type(self, type_name: str) -> Reference:
        """This reference with its type atoms replaced by ``type_name`` (a refinement:
        the caller guarantees the new type is below the old ones)."""
        rest = tuple(a for a in self.atoms if not isinstance(a, TypeAtom))
        return Reference((TypeAtom(type_name), *rest))

    @property
    def type_name(self) -> str | None:
        """The first type atom's type, or None."""
        for atom in self.atoms:
            if isinstance(atom, TypeAtom):
                return atom.type_name
        return None

    def denote(self, world: World) -> ObjectSet:
        return world.wrap(denote_mask(self, world))

    def is_unique(self, world: World) -> bool:
        """True iff the reference denotes exactly one object in ``world``."""
        return int(np.count_nonzero(denote_mask(self, world))) == 1

    def formula(self) -> str:
        """The reference as a formula: ``cup(x) ∧ contains(x, water)``."""
        return format_reference(self, 0)

    def __str__(self) -> str:
        return self.formula()


TRUE = Reference(())


# --- denotation ---------------------------------------------------------------------------


def denote_mask(reference: Reference, world: World) -> np.ndarray:
    """The boolean mask of the objects the reference denotes in ``world``."""
    mask = np.ones(world.size, dtype=bool)
    for atom in reference.atoms:
        mask &= _atom_mask(atom, world)
        if not mask.any():
            break
    return mask


def _atom_mask(atom: Atom, world: World) -> np.ndarray:
    match atom:
        case IdentityAtom(name):
            return world.objects((name,)).mask
        case TypeAtom(type_name):
            if type_name not in world.domain.types:
                return world.nothing.mask
            return world.type_mask(type_name)
        case RelationAtom():
            return _relation_mask(atom, world)
        case AbsentAtom(symbol, position):
            index = world.features.get(Feature(symbol, position))
            return world.everything.mask if index is None else ~index.holders
        case NotAtom(inner):
            return ~_atom_mask(inner, world)
        case ActionAtom(action_name, position, args):
            mask = np.ones(world.size, dtype=bool)
            for relation in expand_action(world.domain, action_name, position, args):
                mask &= _relation_mask(relation, world)
            return mask
    raise TypeError(f"not an atom: {atom!r}")


def _relation_mask(atom: RelationAtom, world: World) -> np.ndarray:
    index = world.features.get(atom.feature)
    if index is None or index.arity != len(atom.args) + 1:
        return world.nothing.mask
    if len(atom.args) == 1:
        return index.having_any(_binary_matching(atom.args[0], index, world))
    term_sets = [
        denote_mask(t.reference, world) if isinstance(t, NestedTerm) else None for t in atom.args
    ]
    matching = np.zeros(len(index.values), dtype=bool)
    for code, value in enumerate(index.values):
        matching[code] = all(
            _term_matches(term, name, term_set, world)
            for term, name, term_set in zip(atom.args, value, term_sets, strict=True)
        )
    return index.having_any(matching)


def _binary_matching(term: Term, index: FeatureIndex, world: World) -> np.ndarray:
    """Which value codes of a binary feature the one other argument accepts."""
    matching = np.zeros(len(index.values), dtype=bool)
    match term:
        case ObjectTerm(name):
            code = index.value_code((name,))
            if code is not None:
                matching[code] = True
        case AnyTerm():
            matching[:] = True
        case NestedTerm(reference):
            objects = index.value_objects(world.index)
            known = objects >= 0
            matching[known] = denote_mask(reference, world)[objects[known]]
    return matching


def _term_matches(term: Term, name: str, term_set: np.ndarray | None, world: World) -> bool:
    match term:
        case ObjectTerm(wanted):
            return name == wanted
        case AnyTerm():
            return True
        case NestedTerm():
            assert term_set is not None
            return bool(term_set[world.index[name]])
    raise TypeError(f"not a term: {term!r}")


# --- action references --------------------------------------------------------------------


def expand_action(
    domain: Domain, action_name: str, position: int, args: tuple[Term, ...]
) -> tuple[RelationAtom, ...]:
    """The positive top-level effects of an action that mention parameter ``position``,
    as relation atoms about ``x``.

    ``args`` fill the other parameters in order; an effect argument that is a constant
    stays that object, an unfilled parameter becomes :data:`ANY`. Each effect is a
    separate atom, so free parameters are existential per effect (a relaxation: it never
    excludes an object the action could have produced). Delete and conditional effects
    are not part of the macro; an effect mentioning ``x`` twice is kept at its first
    mention. Raises KeyError for an unknown action.
    """
    action: Action = domain.actions[action_name]
    variable = action.params[position].name
    others = [p.name for i, p in enumerate(action.params) if i != position]
    bound = dict(zip(others, args, strict=True))
    relations: list[RelationAtom] = []
    for effect in action.effects:
        match effect:
            case Add(atom):
                symbol, fact_args = atom.predicate, atom.args
            case Assign(fluent, value):
                symbol, fact_args = fluent.function, (*fluent.args, value)
            case _:
                continue
        if variable not in fact_args:
            continue
        at = fact_args.index(variable)
        rest = fact_args[:at] + fact_args[at + 1 :]
        terms = tuple(bound.get(a, ANY) if is_variable(a) else ObjectTerm(a) for a in rest)
        relations.append(RelationAtom(symbol, at, terms))
    return tuple(relations)


# --- formulas -----------------------------------------------------------------------------


def _variable(depth: int) -> str:
    if depth < len(_VARIABLES):
        return _VARIABLES[depth]
    return f"x{depth}"


def format_reference(reference: Reference, depth: int) -> str:
    """The formula of ``reference`` with its free variable named for nesting ``depth``."""
    atoms = reference.atoms
    if not atoms:
        return "true"
    if depth == 0 and len(atoms) == 1 and isinstance(atoms[0], IdentityAtom):
        return atoms[0].name
    return " ∧ ".join(format_atom(atom, depth) for atom in atoms)


def format_atom(atom: Atom, depth: int) -> str:
    x = _variable(depth)
    match atom:
        case IdentityAtom(name):
            return f"{x} = {name}"
        case TypeAtom(type_name):
            return f"{type_name}({x})"
        case RelationAtom(symbol, position, args):
            return _format_relation(symbol, position, args, depth)
        case AbsentAtom(symbol, position):
            y = _variable(depth + 1)
            return f"¬∃{y} {symbol}({', '.join(_slots(x, position, y))})"
        case NotAtom(IdentityAtom(name)):
            return f"{x} ≠ {name}"
        case NotAtom(inner):
            return f"¬{format_atom(inner, depth)}"
        case ActionAtom(action, position, args):
            return _format_relation(action, position, args, depth)
    raise TypeError(f"not an atom: {atom!r}")


def _slots(x: str, position: int, other: str) -> list[str]:
    return [other, x] if position == 1 else [x, other] if position == 0 else [x]


def _format_relation(symbol: str, position: int, args: tuple[Term, ...], depth: int) -> str:
    texts: list[str] = []
    nested: list[str] = []
    next_depth = depth + 1
    for term in args:
        match term:
            case ObjectTerm(name):
                texts.append(name)
            case AnyTerm():
                texts.append("_")
            case NestedTerm(inner):
                if len(inner.atoms) == 1 and isinstance(inner.atoms[0], IdentityAtom):
                    texts.append(inner.atoms[0].name)
                    continue
                texts.append(_variable(next_depth))
                nested.append(format_reference(inner, next_depth))
                next_depth += 1
    texts.insert(position, _variable(depth))
    head = f"{symbol}({', '.join(texts)})"
    return " ∧ ".join([head, *nested])
