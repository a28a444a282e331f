"""Action schemas as flat atom lists, the shape invariant synthesis and mutexes reason on.

An object fluent's value is an atom with the value appended (``(position ?t) = ?b`` is
``position(?t, ?b)``), as everywhere in :mod:`services.pddl`. Of an action, a
:class:`FlatSchema` keeps

- ``pre``: the positive atoms of the precondition's top-level conjunction (fluent tests
  included; nothing under ``or``, ``imply``, quantifiers or negations);
- ``adds``: the top-level adds and assigned values (the atoms that hold afterwards);
- ``deletes``: the top-level deletes, and for an ``assign`` whose old value the
  precondition tests, the old value (a fluent has one value, so assigning drops it);
- ``nested``: the predicates and functions that conditional or universal effects add or
  assign (reasoning here does not follow them, so it must not trust groups with them);
- ``distinct``: the pairs of terms the precondition requires to differ.

:class:`Typing` says which terms may denote the same object, from the problem's objects.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from services.pddl.model import (
    Action,
    Add,
    And,
    Assign,
    Atom,
    Condition,
    Delete,
    Effect,
    Equals,
    FluentTerm,
    ForallEffect,
    Not,
    Problem,
    Term,
    When,
    is_variable,
)

FlatAtom = tuple[str, tuple[Term, ...]]


@dataclass(frozen=True, slots=True)
class FlatSchema:
    name: str
    types: dict[str, str]
    pre: tuple[FlatAtom, ...]
    adds: tuple[FlatAtom, ...]
    deletes: tuple[FlatAtom, ...]
    nested: frozenset[str]
    distinct: frozenset[frozenset[Term]]


def flatten(action: Action) -> FlatSchema:
    """The flat schema of ``action`` (module docstring)."""
    pre: list[FlatAtom] = []
    distinct: set[frozenset[Term]] = set()
    for part in _conjuncts(action.precondition):
        match part:
            case Atom(predicate, args):
                pre.append((predicate, args))
            case Equals(FluentTerm(function, args), str() as value):
                pre.append((function, (*args, value)))
            case Not(Equals(str() as left, str() as right)):
                distinct.add(frozenset((left, right)))
    adds: list[FlatAtom] = []
    deletes: list[FlatAtom] = []
    for effect in action.effects:
        match effect:
            case Add(Atom(predicate, args)):
                adds.append((predicate, args))
            case Delete(Atom(predicate, args)):
                deletes.append((predicate, args))
            case Assign(FluentTerm(function, args), value):
                adds.append((function, (*args, value)))
                deletes.extend(atom for atom in pre if atom[0] == function and atom[1][:-1] == args)
    return FlatSchema(
        action.name,
        {p.name: p.type for p in action.params},
        tuple(dict.fromkeys(pre)),
        tuple(dict.fromkeys(adds)),
        tuple(dict.fromkeys(deletes)),
        frozenset(_nested_changes(action.effects, nested=False)),
        frozenset(distinct),
    )


def _conjuncts(condition: Condition) -> Iterator[Condition]:
    if isinstance(condition, And):
        for part in condition.parts:
            yield from _conjuncts(part)
    else:
        yield condition


def _nested_changes(effects: tuple[Effect, ...], nested: bool) -> Iterator[str]:
    for effect in effects:
        match effect:
            case Add(Atom(predicate, _)) if nested:
                yield predicate
            case Assign(FluentTerm(function, _), _) if nested:
                yield function
            case When(_, inner) | ForallEffect(_, inner):
                yield from _nested_changes(inner, nested=True)


class Typing:
    """Which terms of one action may denote the same object of ``problem``."""

    def __init__(self, problem: Problem) -> None:
        self._problem = problem
        self._overlap: dict[tuple[str, str], bool] = {}

    def objects(self, term: Term, types: dict[str, str]) -> frozenset[str] | None:
        """The objects a variable ranges over (None for a constant)."""
        if not is_variable(term):
            return None
        return self._problem.objects_of_type(types.get(term, "object"))

    def may_equal(self, left: Term, right: Term, types: dict[str, str]) -> bool:
        if left == right:
            return True
        if not is_variable(left) and not is_variable(right):
            return False
        if not is_variable(left):
            left, right = right, left
        left_objects = self.objects(left, types)
        assert left_objects is not None
        if not is_variable(right):
            return right in left_objects
        key = (types.get(left, "object"), types.get(right, "object"))
        known = self._overlap.get(key)
        if known is None:
            right_objects = self.objects(right, types)
            assert right_objects is not None
            known = not left_objects.isdisjoint(right_objects)
            self._overlap[key] = known
        return known
