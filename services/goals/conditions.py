"""A referring expression as a PDDL condition on one free variable, so that any service
can re-evaluate it against a new world with the ground semantics of services.pddl.

The translation keeps the meaning of each atom (see services.goals.references):
- `x = o` is `(= ?x o)`; a type `cup(x)` is `(exists (?v - cup) (= ?x ?v))`, which holds
  for subtypes and every parent path too;
- a relation puts `?x` at its position; `ANY` and nested references become existential
  variables (typed by the predicate's or function's declaration), a nested reference
  adding its own condition on that variable; a fluent `f(a..., v)` is `(= (f a...) v)`;
- `¬∃y f(x, y)` (absent attribute) and `¬atom` become `not`; an action reference is the
  conjunction of its expanded effect relations.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

from services.goals.references import (
    AbsentAtom,
    ActionAtom,
    AnyTerm,
    Atom,
    IdentityAtom,
    NestedTerm,
    NotAtom,
    ObjectTerm,
    Reference,
    RelationAtom,
    Term,
    TypeAtom,
    expand_action,
)
from services.pddl.model import (
    And,
    Condition,
    Domain,
    Equals,
    Exists,
    FluentTerm,
    Not,
    Parameter,
)
from services.pddl.model import Atom as PddlAtom
from services.world.goal_condition import FREE_VARIABLE


def reference_condition(
    reference: Reference, domain: Domain, variable: str = FREE_VARIABLE
) -> Condition:
    """The condition that holds for exactly the objects `reference` denotes."""
    return _Translator(domain).reference(reference, variable)


class _Translator:
    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self._fresh: Iterator[int] = itertools.count(1)

    def fresh(self) -> str:
        return f"?v{next(self._fresh)}"

    def reference(self, reference: Reference, variable: str) -> Condition:
        parts = tuple(self.atom(atom, variable) for atom in reference.atoms)
        return parts[0] if len(parts) == 1 else And(parts)

    def atom(self, atom: Atom, x: str) -> Condition:
        match atom:
            case IdentityAtom(name=name):
                return Equals(x, name)
            case TypeAtom(type_name=type_name):
                v = self.fresh()
                return Exists((Parameter(v, type_name),), Equals(x, v))
            case RelationAtom(symbol=symbol, position=position, args=args):
                return self.relation(symbol, position, args, x)
            case AbsentAtom(symbol=symbol, position=position):
                arity = len(self._types(symbol))
                return Not(self.relation(symbol, position, (AnyTerm(),) * (arity - 1), x))
            case NotAtom(atom=inner):
                return Not(self.atom(inner, x))
            case ActionAtom(action=action, position=position, args=args):
                relations = expand_action(self.domain, action, position, args)
                parts = tuple(self.atom(r, x) for r in relations)
                return parts[0] if len(parts) == 1 else And(parts)
        raise TypeError(f"not a reference atom: {atom!r}")

    def relation(self, symbol: str, position: int, args: tuple[Term, ...], x: str) -> Condition:
        types = self._types(symbol)
        others = [i for i in range(len(types)) if i != position]
        slots: list[str] = [""] * len(types)
        slots[position] = x
        params: list[Parameter] = []
        nested: list[Condition] = []
        for index, term in zip(others, args, strict=True):
            match term:
                case ObjectTerm(name=name):
                    slots[index] = name
                case AnyTerm():
                    slots[index] = self.fresh()
                    params.append(Parameter(slots[index], types[index]))
                case NestedTerm(reference=inner):
                    slots[index] = self.fresh()
                    params.append(Parameter(slots[index], types[index]))
                    nested.append(self.reference(inner, slots[index]))
        if symbol in self.domain.functions:
            core: Condition = Equals(FluentTerm(symbol, tuple(slots[:-1])), slots[-1])
        else:
            core = PddlAtom(symbol, tuple(slots))
        body = And((core, *nested)) if nested else core
        return Exists(tuple(params), body) if params else body

    def _types(self, symbol: str) -> list[str]:
        if symbol in self.domain.functions:
            function = self.domain.functions[symbol]
            return [p.type for p in function.params] + [function.value_type]
        if symbol in self.domain.predicates:
            return [p.type for p in self.domain.predicates[symbol].params]
        raise KeyError(f"unknown predicate or function {symbol!r}")


__all__ = ["FREE_VARIABLE", "reference_condition"]
