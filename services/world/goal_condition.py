"""An action goal as a PDDL condition that leaves the binding open (the wire's action goals
and the menus' goals both compile through here).

An action with a set of acceptable objects per parameter asks for the action's positive
top-level effects (adds and assigned values) to hold for *some* binding from those sets,
and lets the planner pick the cheapest one:

    (exists (?t - transportable ?f - furniture)
      (and (choice-drop-t ?t) (choice-drop-f ?f)
           (arm-empty omnirob) (= (position ?t) ?f)))

Rules
    - A parameter with one acceptable object is replaced by it (no variable, no choice).
    - A parameter whose set is every object of its type needs no choice predicate.
    - Otherwise the helper predicate ``choice-<action>-<param>`` holds for exactly the
      objects of the set: :attr:`CompiledGoal.facts` must be added to the initial state
      and :attr:`CompiledGoal.predicates` to the domain.
    - Parameters the effects never mention do not appear in the goal; delete effects,
      conditional and universal effects are not part of it (a goal says what becomes
      true, and a delete's opposite may be another action's precondition).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from services.pddl.compile import CompiledTask, compile_task
from services.pddl.model import (
    Action,
    Add,
    And,
    Assign,
    Atom,
    Condition,
    Equals,
    Exists,
    Fact,
    FluentTerm,
    Parameter,
    Predicate,
    Problem,
    is_variable,
)
from services.pddl.writer import write_condition

# The free variable of an argument's description (a condition on "?x").
FREE_VARIABLE = "?x"


@dataclass(frozen=True, slots=True)
class CompiledGoal:
    condition: Condition
    predicates: tuple[Predicate, ...]
    facts: tuple[Fact, ...]

    @property
    def pddl(self) -> str:
        return write_condition(self.condition)

    def task(self, problem: Problem) -> CompiledTask:
        """The Fast Downward task for ``problem`` with this goal and its choice facts."""
        return compile_task(problem.domain, problem, self.condition, self.facts, self.predicates)


def choice_predicate(action: str, parameter: str) -> str:
    return f"choice-{action}-{parameter.lstrip('?')}"


def compile_goal(problem: Problem, action: Action, sets: Sequence[Sequence[str]]) -> CompiledGoal:
    """The goal condition for ``action`` with ``sets[i]`` acceptable for parameter i."""
    substitution: dict[str, str] = {}
    variables: list[Parameter] = []
    choices: list[Atom] = []
    predicates: list[Predicate] = []
    facts: list[Fact] = []
    mentioned = effect_parameters(action)
    for param, objects in zip(action.params, sets, strict=True):
        if param.name not in mentioned:
            continue
        ordered = tuple(sorted(objects))
        if len(ordered) == 1:
            substitution[param.name] = ordered[0]
            continue
        variables.append(param)
        if frozenset(ordered) == problem.objects_of_type(param.type):
            continue
        name = choice_predicate(action.name, param.name)
        choices.append(Atom(name, (param.name,)))
        predicates.append(Predicate(name, (Parameter("?o", param.type),)))
        facts.extend(Fact(name, (o,)) for o in ordered)

    def term(t: str) -> str:
        return substitution.get(t, t) if is_variable(t) else t

    parts: list[Condition] = list(choices)
    for effect in action.effects:
        match effect:
            case Add(atom):
                parts.append(Atom(atom.predicate, tuple(term(a) for a in atom.args)))
            case Assign(fluent, value):
                parts.append(
                    Equals(
                        FluentTerm(fluent.function, tuple(term(a) for a in fluent.args)),
                        term(value),
                    )
                )
    body: Condition = parts[0] if len(parts) == 1 else And(tuple(parts))
    condition = Exists(tuple(variables), body) if variables else body
    return CompiledGoal(condition, tuple(predicates), tuple(facts))


def effect_parameters(action: Action) -> frozenset[str]:
    """The parameters the action's positive top-level effects mention."""
    names: set[str] = set()
    for effect in action.effects:
        match effect:
            case Add(atom):
                names.update(atom.args)
            case Assign(fluent, value):
                names.update((*fluent.args, value))
    return frozenset(n for n in names if is_variable(n))
