"""What an action makes true wherever it is applied: the effects an action goal asks for.

An action goal (:mod:`services.world.goal_condition`) asks for an action's effects to
hold. Only effects that hold after *every* application can say that in a goal:

- top-level adds and assigned values;
- universal effects over such effects, and conditional effects whose conditions test
  only static facts (no action changes them, none is derived) and equalities: the
  condition reads the same before the action and at the goal, so
  ``(forall (?p) (imply (at ?p ?day ?airport) (done ?p)))`` says in the goal what the
  action did. An action with no top-level add or assign also asks that one of its
  conditional effects applies (``fires``), or a binding for which the action does
  nothing would meet the goal at once.

Deletes are never asked for (a delete's opposite may be another action's precondition),
nor conditional effects on facts that change: what they achieve depends on the state the
action is applied in, which a goal cannot name. An action left with nothing has no goal:
:func:`why_no_goal` says why, the menus do not offer it and compiling its goal is refused
(the goal would be ``(and)``, which holds at once).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import assert_never

from services.pddl import PddlSemanticError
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
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    Parameter,
    When,
    is_variable,
)
from services.pddl.relaxation import changed_names
from services.pddl.writer import write_condition


class NoGoalEffect(PddlSemanticError):
    """An action goal of an action that makes nothing true for sure."""


@dataclass(frozen=True, slots=True)
class GoalEffects:
    """The goal-worthy effects of an action, over its parameters: ``parts`` are atoms,
    fluent values and universal or conditional effects as conditions; ``fires`` (if not
    None) must also hold. ``dropped`` are the conditional adds left out, for the reason."""

    parts: tuple[Condition, ...]
    fires: Condition | None
    dropped: tuple[tuple[Condition, Condition], ...]

    def conditions(self) -> tuple[Condition, ...]:
        return self.parts if self.fires is None else (*self.parts, self.fires)


_STATIC_KEPT = 8
_static_names: dict[int, tuple[Domain, frozenset[str]]] = {}


def _static(domain: Domain) -> frozenset[str]:
    """The predicates and functions no effect changes, kept for the last few domains
    (menus ask for every argument they open)."""
    kept = _static_names.get(id(domain))
    if kept is not None and kept[0] is domain:
        return kept[1]
    static = (frozenset(domain.predicates) | frozenset(domain.functions)) - changed_names(domain)
    if len(_static_names) >= _STATIC_KEPT:
        _static_names.pop(next(iter(_static_names)))
    _static_names[id(domain)] = (domain, static)
    return static


def goal_effects(domain: Domain, action: Action) -> GoalEffects:
    """The effects of ``action`` that a goal asks for (module docstring)."""
    static = _static(domain)
    dropped: list[tuple[Condition, Condition]] = []

    def parts_of(effects: tuple[Effect, ...]) -> list[tuple[Condition, Condition | None]]:
        """Each goal part with the condition under which the action achieves it (None:
        always)."""
        parts: list[tuple[Condition, Condition | None]] = []
        for effect in effects:
            match effect:
                case Add(atom):
                    parts.append((atom, None))
                case Assign(fluent, value):
                    parts.append((Equals(fluent, value), None))
                case Delete():
                    pass
                case When(guard, inner):
                    inside = parts_of(inner)
                    if not _is_static(guard, static):
                        dropped.extend((part, guard) for part, _ in inside)
                    elif inside:
                        body = _conjunction([part for part, _ in inside])
                        fires = [guard if f is None else And((guard, f)) for _, f in inside]
                        parts.append((Imply(guard, body), _disjunction(fires)))
                case ForallEffect(params, inner):
                    inside = parts_of(inner)
                    if inside:
                        body = _conjunction([part for part, _ in inside])
                        fires = [And(()) if f is None else f for _, f in inside]
                        parts.append((Forall(params, body), Exists(params, _disjunction(fires))))
                case _:
                    assert_never(effect)
        return parts

    found = parts_of(action.effects)
    unconditional = any(fires is None for _, fires in found)
    conditions = [fires for _, fires in found if fires is not None]
    fires = None if unconditional or not conditions else _disjunction(conditions)
    return GoalEffects(tuple(part for part, _ in found), fires, tuple(dropped))


def why_no_goal(domain: Domain, action: Action) -> str | None:
    """Why ``action`` has no goal (None if it has one), in a sentence."""
    effects = goal_effects(domain, action)
    if effects.parts:
        return None
    if not effects.dropped:
        return f"action {action.name!r} makes nothing true (its effects only delete)"
    part, guard = effects.dropped[0]
    return (
        f"action {action.name!r} makes nothing true for sure: it achieves "
        f"{write_condition(part)} only when {write_condition(guard)}, which actions change, "
        "so what it does depends on when it is done"
    )


def check_goal(domain: Domain, action: Action) -> GoalEffects:
    """The action's goal effects; raises :class:`NoGoalEffect` if it has none."""
    reason = why_no_goal(domain, action)
    if reason is not None:
        raise NoGoalEffect(f"{reason}: it has no goal to ask for")
    return goal_effects(domain, action)


def goal_parameters(domain: Domain, action: Action) -> frozenset[str]:
    """The parameters the goal mentions (the others are left to the planner)."""
    params = {p.name for p in action.params}
    names = {t for c in goal_effects(domain, action).conditions() for t in _free_terms(c)}
    return frozenset(names & params)


def substitute(condition: Condition, terms: Mapping[str, str]) -> Condition:
    """``condition`` with its free variables in ``terms`` replaced."""

    def term(t: str) -> str:
        return terms.get(t, t) if is_variable(t) else t

    def side(s: str | FluentTerm) -> str | FluentTerm:
        return (
            FluentTerm(s.function, tuple(map(term, s.args)))
            if isinstance(s, FluentTerm)
            else term(s)
        )

    def bound(params: tuple[Parameter, ...]) -> dict[str, str]:
        return {k: v for k, v in terms.items() if k not in {p.name for p in params}}

    match condition:
        case Atom(predicate, args):
            return Atom(predicate, tuple(map(term, args)))
        case Equals(left, right):
            return Equals(side(left), side(right))
        case Not(body):
            return Not(substitute(body, terms))
        case And(parts):
            return And(tuple(substitute(p, terms) for p in parts))
        case Or(parts):
            return Or(tuple(substitute(p, terms) for p in parts))
        case Imply(antecedent, consequent):
            return Imply(substitute(antecedent, terms), substitute(consequent, terms))
        case Exists(params, body):
            return Exists(params, substitute(body, bound(params)))
        case Forall(params, body):
            return Forall(params, substitute(body, bound(params)))
        case _:
            assert_never(condition)


def _free_terms(condition: Condition) -> Iterator[str]:
    """The variables of ``condition`` that no quantifier in it binds."""
    match condition:
        case Atom(_, args):
            yield from (a for a in args if is_variable(a))
        case Equals(left, right):
            for s in (left, right):
                args = s.args if isinstance(s, FluentTerm) else (s,)
                yield from (a for a in args if is_variable(a))
        case Not(body):
            yield from _free_terms(body)
        case And(parts) | Or(parts):
            for part in parts:
                yield from _free_terms(part)
        case Imply(antecedent, consequent):
            yield from _free_terms(antecedent)
            yield from _free_terms(consequent)
        case Exists(params, body) | Forall(params, body):
            names = {p.name for p in params}
            yield from (t for t in _free_terms(body) if t not in names)
        case _:
            assert_never(condition)


def _is_static(condition: Condition, static: frozenset[str]) -> bool:
    """Whether every atom and fluent ``condition`` tests is of a static name."""
    match condition:
        case Atom(predicate, _):
            return predicate in static
        case Equals(left, right):
            return all(s.function in static for s in (left, right) if isinstance(s, FluentTerm))
        case Not(body) | Exists(_, body) | Forall(_, body):
            return _is_static(body, static)
        case And(parts) | Or(parts):
            return all(_is_static(p, static) for p in parts)
        case Imply(antecedent, consequent):
            return _is_static(antecedent, static) and _is_static(consequent, static)
        case _:
            assert_never(condition)


def _conjunction(parts: list[Condition]) -> Condition:
    return parts[0] if len(parts) == 1 else And(tuple(parts))


def _disjunction(parts: list[Condition]) -> Condition:
    return parts[0] if len(parts) == 1 else Or(tuple(parts))
