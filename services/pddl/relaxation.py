"""The delete relaxation of a domain as lifted rules over atoms.

A :class:`Body` is the relaxed, conjunctive part of a condition: positive atoms that must
be reachable (object-fluent tests ``(= (f x) v)`` become atoms ``f(x, v)``), typed
variables, and the negative tests that can be decided without search. A :class:`Rule`
derives its head atoms from a body. A condition is first split into its alternatives
(:mod:`services.pddl.alternatives`: disjunctions become several bodies, universal
conditions and dynamic negations are dropped); relaxing one alternative keeps every
instance that satisfies it (an over-approximation):

* ``Not`` is kept only when it is static: an inequality ``(not (= ?x ?y))``, or a negated
  atom or fluent test whose predicate or function no action ever changes;
* positive ``(= ?x ?y)`` / ``(= ?x c)`` unify their sides;
* ``Exists`` variables become extra, renamed variables of the body.

Delete effects are ignored; an ``assign`` adds its new value; a conditional effect adds its
atoms under the action's condition and its own; ``forall`` effect variables are further
body variables. The effects under one condition share its rules (one per alternative),
so the body is joined once for all of them. An axiom is a rule from each alternative of
its body to its derived atom; derived predicates are never static, so their negations
are relaxed to true.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from itertools import count
from typing import assert_never

from services.pddl.alternatives import Conjunction, alternatives
from services.pddl.axioms import changed_predicates
from services.pddl.model import (
    Action,
    Add,
    And,
    Assign,
    Atom,
    Condition,
    Delete,
    Domain,
    Effect,
    Equals,
    Exists,
    FluentTerm,
    ForallEffect,
    Not,
    Parameter,
    Term,
    When,
    is_variable,
)


@dataclass(frozen=True, slots=True)
class Pattern:
    """An atom over terms, fluent values appended: ``(position ?t ?b)``."""

    predicate: str
    terms: tuple[Term, ...]

    def variables(self) -> tuple[str, ...]:
        """Distinct variables in order of first occurrence."""
        return tuple(dict.fromkeys(t for t in self.terms if is_variable(t)))


@dataclass(frozen=True, slots=True)
class Body:
    """A relaxed condition. ``types`` lists each variable's required types (a unified
    variable may carry several). ``absent`` atoms must not hold in the initial state
    (their predicates are static); ``distinct`` pairs must differ. A variable unified with
    a constant leaves its type as a ``(constant, type)`` pair to check. ``satisfiable`` is
    False when unification or a static test already failed."""

    atoms: tuple[Pattern, ...]
    types: Mapping[str, tuple[str, ...]]
    absent: tuple[Pattern, ...] = ()
    distinct: tuple[tuple[Term, Term], ...] = ()
    constant_types: tuple[tuple[str, str], ...] = ()
    satisfiable: bool = True

    def variables(self) -> tuple[str, ...]:
        return tuple(self.types)


@dataclass(frozen=True, slots=True)
class Rule:
    """Each of ``heads`` is reachable for every assignment that satisfies ``body``."""

    action: str
    heads: tuple[Pattern, ...]
    body: Body


def changed_names(domain: Domain) -> frozenset[str]:
    """Predicates and functions that some effect adds, deletes or assigns, and the derived
    predicates (they follow the state); the others are static, so their initial facts
    are all the facts they will ever have."""
    names = domain.derived_predicates()
    for action in domain.actions.values():
        names |= changed_predicates(action.effects)
    return names


class _Collector:
    """Accumulates the parts of one body while walking a condition."""

    def __init__(self, static: frozenset[str], fresh: count[int]) -> None:
        self.static = static
        self.fresh = fresh
        self.atoms: list[Pattern] = []
        self.types: dict[str, list[str]] = {}
        self.absent: list[Pattern] = []
        self.distinct: list[tuple[Term, Term]] = []
        self.equal: list[tuple[Term, Term]] = []

    def declare(self, params: tuple[Parameter, ...], renaming: dict[str, str]) -> dict[str, str]:
        """Declare quantified variables under fresh names; returns the extended renaming."""
        renaming = dict(renaming)
        for param in params:
            name = f"{param.name}#{next(self.fresh)}"
            renaming[param.name] = name
            self.types[name] = [param.type]
        return renaming

    def walk(self, condition: Condition, renaming: dict[str, str]) -> None:
        def rename(terms: tuple[Term, ...]) -> tuple[Term, ...]:
            return tuple(renaming.get(t, t) for t in terms)

        def rename_pair(left: Term, right: Term) -> tuple[Term, Term]:
            return renaming.get(left, left), renaming.get(right, right)

        # A fluent stands on the left of '=' only (the parser and check_condition see to
        # it), so the right side is a term; an '=' built otherwise is relaxed to true.
        match condition:
            case Atom(predicate, args):
                self.atoms.append(Pattern(predicate, rename(args)))
            case Equals(FluentTerm(function, args), str() as value):
                self.atoms.append(Pattern(function, rename((*args, value))))
            case Equals(str() as left, str() as right):
                self.equal.append(rename_pair(left, right))
            case Not(Atom(predicate, args)) if predicate in self.static:
                self.absent.append(Pattern(predicate, rename(args)))
            case Not(Equals(FluentTerm(function, args), str() as value)) if function in self.static:
                self.absent.append(Pattern(function, rename((*args, value))))
            case Not(Equals(str() as left, str() as right)):
                self.distinct.append(rename_pair(left, right))
            case And(parts):
                for part in parts:
                    self.walk(part, renaming)
            case Exists(params, body):
                self.walk(body, self.declare(params, renaming))
            case _:
                pass  # what alternatives() leaves out: relaxed to true

    def body(self) -> tuple[Body, dict[str, Term]]:
        """The body with equalities unified away, and the substitution that did it."""
        substitution: dict[str, Term] = {}

        def resolve(term: Term) -> Term:
            while term in substitution:
                term = substitution[term]
            return term

        satisfiable = True
        for left, right in self.equal:
            left, right = resolve(left), resolve(right)
            if left == right:
                continue
            if is_variable(left):
                substitution[left] = right
            elif is_variable(right):
                substitution[right] = left
            else:
                satisfiable = False

        def apply(pattern: Pattern) -> Pattern:
            return Pattern(pattern.predicate, tuple(resolve(t) for t in pattern.terms))

        types: dict[str, list[str]] = {}
        constant_types: list[tuple[str, str]] = []
        for variable, required in self.types.items():
            target = resolve(variable)
            if is_variable(target):
                types.setdefault(target, []).extend(required)
            else:
                constant_types.extend((target, t) for t in required)
        distinct = []
        for left, right in self.distinct:
            left, right = resolve(left), resolve(right)
            if left == right:
                satisfiable = False
            elif is_variable(left) or is_variable(right):
                distinct.append((left, right))
        body = Body(
            atoms=tuple(dict.fromkeys(apply(p) for p in self.atoms)),
            types={v: tuple(dict.fromkeys(ts)) for v, ts in types.items()},
            absent=tuple(apply(p) for p in self.absent),
            distinct=tuple(distinct),
            constant_types=tuple(dict.fromkeys(constant_types)),
            satisfiable=satisfiable,
        )
        return body, {v: resolve(v) for v in self.types}


def relax_condition(
    condition: Condition,
    params: tuple[Parameter, ...],
    static: frozenset[str],
    fresh: count[int] | None = None,
) -> tuple[Body, dict[str, Term]]:
    """Relax a conjunctive ``condition`` (one alternative, as :func:`alternatives` gives
    them) with ``params`` free. Returns the body and where each parameter ended up after
    unification (itself, another variable, or a constant)."""
    collector = _Collector(static, fresh or count())
    for param in params:
        collector.types[param.name] = [param.type]
    collector.walk(condition, {})
    body, substitution = collector.body()
    return body, {p.name: substitution[p.name] for p in params}


def relax_alternatives(
    condition: Condition,
    params: tuple[Parameter, ...],
    static: frozenset[str],
    fresh: count[int] | None = None,
) -> list[tuple[Conjunction, Body, dict[str, Term]]]:
    """Each satisfiable alternative of ``condition``, relaxed as by :func:`relax_condition`."""
    fresh = fresh or count()
    relaxed = []
    for alternative in alternatives(condition, static):
        body, placement = relax_condition(And(alternative), params, static, fresh)
        if body.satisfiable:
            relaxed.append((alternative, body, placement))
    return relaxed


def axiom_rules(domain: Domain, static: frozenset[str]) -> list[Rule]:
    """One rule per alternative of each axiom's body, to its derived atom."""
    rules: list[Rule] = []
    fresh = count()
    for axiom in domain.axioms:
        for _, body, placement in relax_alternatives(axiom.body, axiom.params, static, fresh):
            terms = tuple(placement[p.name] for p in axiom.params)
            head = Pattern(axiom.predicate, terms)
            rules.append(Rule(f":derived {axiom.predicate}", (head,), body))
    return rules


def action_rules(action: Action, static: frozenset[str]) -> list[Rule]:
    """Per condition the effects are under (the precondition, and with each conditional
    effect's own), one rule per alternative for all its add and assign effects."""
    rules: list[Rule] = []
    fresh = count()

    def visit(
        effects: tuple[Effect, ...], condition: Condition, params: tuple[Parameter, ...]
    ) -> None:
        heads: list[Pattern] = []
        for effect in effects:
            match effect:
                case Add(Atom(predicate, args)):
                    heads.append(Pattern(predicate, args))
                case Assign(FluentTerm(function, args), value):
                    heads.append(Pattern(function, (*args, value)))
                case When(guard, inner):
                    visit(inner, And((condition, guard)), params)
                case ForallEffect(inner_params, inner):
                    visit(inner, condition, params + inner_params)
                case Delete():
                    pass  # the delete relaxation
                case _:
                    assert_never(effect)
        if heads:
            emit(tuple(dict.fromkeys(heads)), condition, params)

    def emit(
        heads: tuple[Pattern, ...], condition: Condition, params: tuple[Parameter, ...]
    ) -> None:
        for _, body, placement in relax_alternatives(condition, params, static, fresh):
            placed = tuple(
                replace(head, terms=tuple(placement.get(t, t) for t in head.terms))
                for head in heads
            )
            rules.append(Rule(action.name, tuple(dict.fromkeys(placed)), body))

    visit(action.effects, action.precondition, action.params)
    return rules
