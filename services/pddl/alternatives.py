"""A condition's relaxed alternatives: disjunctions split, as Fast Downward's translator
splits them, instead of relaxed to true.

:func:`alternatives` rewrites a condition into a disjunction of conjunctions (the
*alternatives*) whose union holds every state and binding that satisfy it, negations
pushed inward on the way (``(not (or a b))`` is ``(and (not a) (not b))``, ``(imply a b)``
is ``(or (not a) b)``). Only what relaxed reachability evaluates survives in an
alternative: atoms, equalities, fluent tests, negations of static atoms and of
equalities, and existentials over such conjunctions. What it relaxes to true is dropped
on the way, so that a disjunction with a part that relaxes to true is true:

* a negated atom or fluent test whose name some effect changes (or derived);
* a universal condition (and a negated existential): Fast Downward compiles them to
  negated axioms, which its exploration relaxes to true as well.

An alternative is dropped when another one is a subset of it (it adds no bindings). The
alternatives grow as a product over conjunctions; past :data:`MAX_ALTERNATIVES` the
disjunctions with the most alternatives are relaxed to true again, one by one (still an
over-approximation, only a looser one).
"""

from __future__ import annotations

from itertools import product

from services.pddl.model import (
    And,
    Atom,
    Condition,
    Equals,
    Exists,
    FluentTerm,
    Forall,
    Imply,
    Not,
    Or,
)

MAX_ALTERNATIVES = 64
"""At most this many alternatives per condition (each becomes rules and a network)."""

Conjunction = tuple[Condition, ...]
"""The parts of one alternative, each an atom, equality, kept negation or existential."""

_TRUE: list[Conjunction] = [()]


def alternatives(condition: Condition, static: frozenset[str]) -> list[Conjunction]:
    """The relaxed alternatives of ``condition`` (module docstring); none if it can never
    hold (``(or)``), one empty conjunction if it relaxes to true. ``static`` names the
    predicates and functions that no effect changes."""
    return _Rewriter(static).rewrite(condition, positive=True)


class _Rewriter:
    def __init__(self, static: frozenset[str]) -> None:
        self.static = static

    def rewrite(self, condition: Condition, positive: bool) -> list[Conjunction]:
        """The alternatives of ``condition`` if ``positive``, else of its negation."""
        match condition:
            case Atom() | Equals():
                if positive:
                    return [(condition,)]
                return [(Not(condition),)] if self._negation_kept(condition) else _TRUE
            case Not(body):
                return self.rewrite(body, not positive)
            case And(parts):
                return self._both(parts, positive) if positive else self._either(parts, False)
            case Or(parts):
                return self._either(parts, True) if positive else self._both(parts, False)
            case Imply(antecedent, consequent):
                if positive:
                    return _union([self.rewrite(antecedent, False), self.rewrite(consequent, True)])
                return _product([self.rewrite(antecedent, True), self.rewrite(consequent, False)])
            case Exists(params, body) if positive:
                return [(Exists(params, And(c)),) if c else () for c in self.rewrite(body, True)]
            case Forall(params, body) if not positive:
                return [(Exists(params, And(c)),) if c else () for c in self.rewrite(body, False)]
            case Exists() | Forall():
                return _TRUE  # a universal: relaxed to true
        raise TypeError(f"not a condition: {condition!r}")

    def _negation_kept(self, condition: Atom | Equals) -> bool:
        match condition:
            case Atom(predicate, _):
                return predicate in self.static
            case Equals(FluentTerm(function, _), str()):
                return function in self.static
            case Equals(str(), str()):
                return True
        return False

    def _both(self, parts: tuple[Condition, ...], positive: bool) -> list[Conjunction]:
        return _product([self.rewrite(part, positive) for part in parts])

    def _either(self, parts: tuple[Condition, ...], positive: bool) -> list[Conjunction]:
        return _union([self.rewrite(part, positive) for part in parts])


def _union(options: list[list[Conjunction]]) -> list[Conjunction]:
    merged = _minimal([c for option in options for c in option])
    return merged if len(merged) <= MAX_ALTERNATIVES else _TRUE


def _product(factors: list[list[Conjunction]]) -> list[Conjunction]:
    """Every way of picking one alternative per factor; the widest factors are relaxed
    to true while the product would exceed :data:`MAX_ALTERNATIVES`."""
    factors = [f for f in factors if f != _TRUE]
    if any(not f for f in factors):
        return []
    while _size(factors) > MAX_ALTERNATIVES:
        factors.remove(max(factors, key=len))
    return _minimal([tuple(p for part in pick for p in part) for pick in product(*factors)])


def _size(factors: list[list[Conjunction]]) -> int:
    size = 1
    for factor in factors:
        size *= len(factor)
    return size


def _minimal(conjunctions: list[Conjunction]) -> list[Conjunction]:
    """Without repeats within or across conjunctions, and without a conjunction that
    contains another (its bindings are among the other's)."""
    unique = list(dict.fromkeys(tuple(dict.fromkeys(c)) for c in conjunctions))
    sets = [frozenset(c) for c in unique]
    return [
        c
        for i, c in enumerate(unique)
        if not any(j != i and sets[j] < sets[i] for j in range(len(unique)))
        and sets.index(sets[i]) == i
    ]
