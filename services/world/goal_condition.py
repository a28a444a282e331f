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
    - The effects asked for are those the action makes true wherever it is applied
      (:mod:`services.world.goal_effects`): top-level adds and assigned values, and
      universal and conditional effects on static conditions; never deletes. An action
      without any has no goal: compiling it raises ``NoGoalEffect`` saying why.
    - Parameters the goal never mentions do not appear in it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from services.pddl.compile import CompiledTask, compile_task
from services.pddl.model import (
    Action,
    And,
    Atom,
    Condition,
    Domain,
    Exists,
    Fact,
    Parameter,
    Predicate,
    Problem,
)
from services.pddl.writer import write_condition
from services.world.goal_effects import check_goal, goal_parameters, substitute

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
    """The goal condition for ``action`` with ``sets[i]`` acceptable for parameter i;
    raises ``NoGoalEffect`` if the action has no goal-worthy effect."""
    effects = check_goal(problem.domain, action)
    substitution: dict[str, str] = {}
    variables: list[Parameter] = []
    choices: list[Atom] = []
    predicates: list[Predicate] = []
    facts: list[Fact] = []
    mentioned = goal_parameters(problem.domain, action)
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
    parts: list[Condition] = list(choices)
    parts += [substitute(c, substitution) for c in effects.conditions()]
    body: Condition = parts[0] if len(parts) == 1 else And(tuple(parts))
    condition = Exists(tuple(variables), body) if variables else body
    return CompiledGoal(condition, tuple(predicates), tuple(facts))


def effect_parameters(domain: Domain, action: Action) -> frozenset[str]:
    """The parameters the action's goal mentions (see :func:`goal_parameters`)."""
    return goal_parameters(domain, action)
