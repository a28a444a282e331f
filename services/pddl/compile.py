"""Compiling a task into PDDL that Fast Downward's translator accepts.

Fast Downward reads neither object fluents nor a type with several parents, so:

* every type except ``object`` becomes a unary predicate that holds for each object of
  the type or a subtype (an ``either`` type: of any member type); objects are written untyped, and each action parameter or
  quantified variable is guarded by its type predicate (``exists`` conjoins the guard,
  ``forall`` implies from it, a ``forall`` effect conditions on it);
* an object fluent ``f`` of arity n becomes a predicate ``f`` of arity n+1 (value last);
  ``(= (f x) v)`` becomes ``(f x v)``; ``(assign (f x) v)`` deletes every old value with
  ``(forall (?old) (when (f x ?old) (not (f x ?old))))`` and adds ``(f x v)`` (when the
  old value is ``v``, the add wins, as in every PDDL planner);
* nested conditional effects are flattened into one ``when`` with the conjoined
  condition;
* action costs are kept: numeric functions, ``(increase (total-cost) ...)`` effects,
  numeric values in ``:init`` and the problem's ``:metric``, so that Fast Downward
  optimises them (without a metric, it counts every action as 1);
* axioms are passed through (Fast Downward reads derived predicates), their parameters
  guarded by type like an action's.

Action names and parameter order are unchanged, so a plan of the compiled task is a plan
of the original; :meth:`CompiledTask.decode` checks each step against the domain.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from typing import assert_never

from services.pddl.errors import PddlSemanticError
from services.pddl.model import (
    NUMBER,
    ROOT_TYPE,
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
    Fact,
    FluentTerm,
    Forall,
    ForallEffect,
    Imply,
    Not,
    Or,
    Parameter,
    Predicate,
    Problem,
    When,
    type_members,
)
from services.pddl.vocabulary import Vocabulary, check_condition
from services.pddl.writer import write_condition, write_cost, write_term

_INDENT = "  "
_OLD_VALUE = "?old"


@dataclass(frozen=True, slots=True)
class GroundStep:
    """One ground action of a plan, in the original domain's names."""

    action: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.action, *self.args))})"


@dataclass(frozen=True, slots=True)
class CompiledTask:
    domain: Domain
    domain_text: str
    problem_text: str

    def decode(self, line: str) -> GroundStep:
        """A plan-file line ``(grasp omnirob cup01 shelf02)`` as a checked step."""
        words = line.strip().strip("()").lower().split()
        if not words:
            raise PddlSemanticError(f"empty plan step {line!r}")
        action = self.domain.actions.get(words[0])
        if action is None or len(words) - 1 != len(action.params):
            raise PddlSemanticError(f"plan step {line!r} matches no action of the domain")
        return GroundStep(words[0], tuple(words[1:]))


def compile_task(
    domain: Domain,
    problem: Problem,
    goal: Condition | None = None,
    extra_facts: Iterable[Fact] = (),
    extra_predicates: Iterable[Predicate] = (),
) -> CompiledTask:
    """Compile ``problem`` with ``goal`` (default: the problem's own goal) for Fast
    Downward. ``extra_facts`` are added to the initial state; their predicates, if not
    in the domain, are declared from ``extra_predicates`` or, failing that, as untyped
    predicates of the facts' arity. They let a goal name helper sets such as
    ``(choice0 ?x)``. Raises PddlSemanticError if the goal does not check."""
    goal = problem.goal if goal is None else goal
    if goal is None:
        raise PddlSemanticError(f"problem {problem.name!r} has no goal and none was given")
    extra_facts = tuple(extra_facts)
    helpers = _helper_predicates(domain, extra_facts, extra_predicates)
    augmented = replace(domain, predicates={**domain.predicates, **helpers})
    check_condition(goal, Vocabulary(augmented, problem.all_objects()), {}, "in the goal")
    names = _Names(augmented)
    compiled_goal = _condition(goal, names)
    domain_text = _domain_text(augmented, names)
    return CompiledTask(
        domain, domain_text, _problem_text(problem, compiled_goal, extra_facts, names)
    )


def _helper_predicates(
    domain: Domain, facts: tuple[Fact, ...], declared: Iterable[Predicate]
) -> dict[str, Predicate]:
    helpers = {p.name: p for p in declared}
    for fact in facts:
        if fact.predicate not in helpers and fact.predicate not in domain.predicates:
            params = tuple(Parameter(f"?x{i}") for i in range(len(fact.args)))
            helpers[fact.predicate] = Predicate(fact.predicate, params)
    for name in helpers:
        if name in domain.predicates or name in domain.functions:
            raise PddlSemanticError(f"helper predicate {name!r} is already declared by the domain")
    return helpers


class _Names:
    """The type predicates' names, chosen not to clash with any domain name: one per
    declared type, and one per ``either`` type as the compilation meets it (so the
    domain's predicates are listed after its actions and the goal are compiled)."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self._taken = set(domain.predicates) | set(domain.functions)
        self._taken |= set(domain.numeric_functions)
        self.type_predicate: dict[str, str] = {}
        for type_name in domain.types:
            if type_name != ROOT_TYPE:
                self._allocate(type_name)

    def _allocate(self, type_name: str) -> str:
        members = type_members(type_name)
        name = f"type-{members[0]}" if len(members) == 1 else f"type-either-{'-'.join(members)}"
        while name in self._taken:
            name += "-"
        self._taken.add(name)
        self.type_predicate[type_name] = name
        return name

    def guard(self, param: Parameter) -> Condition | None:
        if param.type == ROOT_TYPE:
            return None
        name = self.type_predicate.get(param.type) or self._allocate(param.type)
        return Atom(name, (param.name,))

    def guards(self, params: Iterable[Parameter]) -> tuple[Condition, ...]:
        return tuple(g for p in params if (g := self.guard(p)) is not None)


def _untyped(params: Iterable[Parameter]) -> tuple[Parameter, ...]:
    return tuple(Parameter(p.name) for p in params)


def _condition(condition: Condition, names: _Names) -> Condition:
    """The condition over predicates only, quantified variables guarded by type."""
    match condition:
        case Equals(FluentTerm(function, args), str() as value):
            return Atom(function, (*args, value))
        case Not(body):
            return Not(_condition(body, names))
        case And(parts):
            return And(tuple(_condition(p, names) for p in parts))
        case Or(parts):
            return Or(tuple(_condition(p, names) for p in parts))
        case Imply(antecedent, consequent):
            return Imply(_condition(antecedent, names), _condition(consequent, names))
        case Exists(params, body):
            inner = _condition(body, names)
            return Exists(_untyped(params), And((*names.guards(params), inner)))
        case Forall(params, body):
            inner = _condition(body, names)
            guards = names.guards(params)
            return Forall(_untyped(params), Imply(And(guards), inner) if guards else inner)
    return condition


@dataclass(frozen=True, slots=True)
class _FlatEffect:
    """``(forall params (when condition literal))``, the only shape written."""

    params: tuple[Parameter, ...]
    condition: tuple[Condition, ...]
    literal: Condition


def _flatten(
    effects: tuple[Effect, ...],
    names: _Names,
    params: tuple[Parameter, ...] = (),
    condition: tuple[Condition, ...] = (),
) -> Iterator[_FlatEffect]:
    for effect in effects:
        match effect:
            case Add(atom):
                yield _FlatEffect(params, condition, atom)
            case Delete(atom):
                yield _FlatEffect(params, condition, Not(atom))
            case Assign(FluentTerm(function, args), value):
                old = Atom(function, (*args, _OLD_VALUE))
                yield _FlatEffect((*params, Parameter(_OLD_VALUE)), (*condition, old), Not(old))
                yield _FlatEffect(params, condition, Atom(function, (*args, value)))
            case When(guard, inner):
                yield from _flatten(inner, names, params, (*condition, _condition(guard, names)))
            case ForallEffect(inner_params, inner):
                guards = names.guards(inner_params)
                yield from _flatten(
                    inner, names, (*params, *_untyped(inner_params)), (*condition, *guards)
                )
            case _:
                assert_never(effect)


def _write_flat(effect: _FlatEffect) -> str:
    text = write_condition(effect.literal)
    if effect.condition:
        parts = effect.condition
        guard = write_condition(parts[0] if len(parts) == 1 else And(parts))
        text = f"(when {guard} {text})"
    if effect.params:
        text = f"(forall ({' '.join(p.name for p in effect.params)}) {text})"
    return text


def _domain_text(domain: Domain, names: _Names) -> str:
    actions = []
    for action in domain.actions.values():
        precondition = And((*names.guards(action.params), _condition(action.precondition, names)))
        effects = [_write_flat(e) for e in _flatten(action.effects, names)]
        if action.cost is not None:
            effects.append(write_cost(action.cost))
        actions.append(
            f"\n{_INDENT * 2}".join(
                (
                    f"(:action {action.name}",
                    f":parameters ({' '.join(p.name for p in action.params)})",
                    f":precondition {write_condition(precondition)}",
                    f":effect (and {' '.join(effects)}))",
                )
            )
        )
    axioms = []
    for axiom in domain.axioms:
        head = " ".join((axiom.predicate, *(p.name for p in axiom.params)))
        body = And((*names.guards(axiom.params), _condition(axiom.body, names)))
        axioms.append(f"(:derived ({head})\n{_INDENT * 2}{write_condition(body)})")
    predicates = [f"({name} ?x)" for name in names.type_predicate.values()]
    predicates += [
        f"({' '.join((p.name, *(f'?x{i}' for i in range(p.arity))))})"
        for p in domain.predicates.values()
    ]
    predicates += [
        f"({' '.join((f.name, *(f'?x{i}' for i in range(f.arity)), '?value'))})"
        for f in domain.functions.values()
    ]
    requirements = ":adl :equality" + (" :action-costs" if domain.numeric_functions else "")
    requirements += " :derived-predicates" if domain.axioms else ""
    sections = [f"(define (domain {domain.name})", f"(:requirements {requirements})"]
    if domain.constants:
        sections.append(_block(":constants", list(domain.constants)))
    sections.append(_block(":predicates", predicates))
    if domain.numeric_functions:
        numeric = [
            f"({' '.join((f.name, *(f'?x{i}' for i in range(f.arity))))}) - {NUMBER}"
            for f in domain.numeric_functions.values()
        ]
        sections.append(_block(":functions", numeric))
    sections += axioms
    sections += actions
    return f"\n{_INDENT}".join(sections) + ")\n"


def _problem_text(problem: Problem, goal: Condition, extra: tuple[Fact, ...], names: _Names) -> str:
    """``goal`` is compiled already."""
    domain = problem.domain
    type_facts = [
        f"({names.type_predicate[t]} {obj})"
        for obj, obj_type in problem.all_objects().items()
        for t in sorted(domain.ancestors(obj_type) - {ROOT_TYPE})
    ]
    type_facts += [
        f"({predicate} {obj})"
        for type_name, predicate in names.type_predicate.items()
        if len(type_members(type_name)) > 1
        for obj in sorted(problem.objects_of_type(type_name))
    ]
    facts = type_facts + sorted({str(f) for f in (*problem.init, *extra)})
    facts += [f"(= {f} {value})" for f, value in sorted(problem.numbers.items())]
    sections = [f"(define (problem {problem.name})", f"(:domain {domain.name})"]
    if problem.objects:
        sections.append(_block(":objects", list(problem.objects)))
    sections.append(_block(":init", facts))
    sections.append(f"(:goal {write_condition(goal)})")
    if problem.metric is not None:
        sections.append(f"(:metric minimize {write_term(problem.metric)})")
    return f"\n{_INDENT}".join(sections) + ")\n"


def _block(keyword: str, lines: list[str]) -> str:
    body = f"\n{_INDENT * 2}".join(lines)
    return f"({keyword}\n{_INDENT * 2}{body})"
