"""From a wire `Goal` to the PDDL condition that planner and executor test and plan for,
and the re-evaluation of a goal's descriptions in a changed world.

A goal is either raw PDDL (`PddlGoal`) or an action goal (`ActionGoal`: an action with one
set of acceptable objects per parameter), compiled by `compile_goal` so that the planner picks
the cheapest binding. Anything that does not check against the domain and the problem's
objects raises `InvalidGoal` with a message that names the bad value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import assert_never

import msgspec

from schemas.goals import ActionGoal, ArgumentChoice, Goal, PddlGoal
from services.pddl import Condition, Fact, PddlError, Predicate, Problem, State
from services.pddl.parser import parse_condition
from services.pddl.semantics import holds
from services.pddl.writer import write_condition
from services.world.goal_condition import FREE_VARIABLE, compile_goal


class WorldError(ValueError):
    """The root of this layer's errors; the message names the bad value."""


class InvalidGoal(WorldError):
    """A goal that does not check against the domain and the problem's objects."""


@dataclass(frozen=True)
class ResolvedGoal:
    condition: Condition
    extra_facts: tuple[Fact, ...] = ()  # the choice sets, added to the initial state
    extra_predicates: tuple[Predicate, ...] = ()

    def holds_in(self, state: State, problem: Problem) -> bool:
        return holds(self.condition, state.with_facts(self.extra_facts), problem)


def resolve_goal(goal: Goal, problem: Problem) -> ResolvedGoal:
    """The condition of `goal` over `problem`; raises InvalidGoal saying what is wrong."""
    match goal:
        case PddlGoal(pddl=text):
            if not text.strip():
                raise InvalidGoal("empty goal: give a PDDL condition or an action with arguments")
            try:
                return ResolvedGoal(parse_condition(text, problem))
            except PddlError as error:
                raise InvalidGoal(str(error)) from None
        case ActionGoal():
            return _resolve_action_goal(goal, problem)
        case _:
            assert_never(goal)


def _resolve_action_goal(goal: ActionGoal, problem: Problem) -> ResolvedGoal:
    action = problem.domain.actions.get(goal.action)
    if action is None:
        raise InvalidGoal(
            f"unknown action {goal.action!r} (known: {', '.join(sorted(problem.domain.actions))})"
        )
    if len(goal.arguments) != len(action.params):
        raise InvalidGoal(
            f"action {action.name!r} takes {len(action.params)} arguments "
            f"({' '.join(p.name for p in action.params)}), "
            f"got {len(goal.arguments)}"
        )
    sets = []
    for param, argument in zip(action.params, goal.arguments, strict=True):
        if not argument.objects:
            raise InvalidGoal(f"{param.name} of {action.name!r}: no acceptable object")
        allowed = problem.objects_of_type(param.type)
        for obj in argument.objects:
            if obj not in allowed:
                what = problem.all_objects().get(obj)
                kind = f"a {what}" if what else "unknown"
                raise InvalidGoal(
                    f"{param.name} of {action.name!r} must be a {param.type}: {obj!r} is {kind}"
                )
        sets.append(tuple(argument.objects))
    try:
        compiled = compile_goal(problem, action, sets)
    except PddlError as error:  # an action without a goal-worthy effect
        raise InvalidGoal(str(error)) from None
    return ResolvedGoal(compiled.condition, compiled.facts, compiled.predicates)


@dataclass(frozen=True)
class Refreshed:
    """A goal re-evaluated in a new world: the goal to plan, and what changed, in words."""

    goal: Goal
    changes: tuple[str, ...] = ()


def refresh_goal(goal: Goal, problem: Problem) -> Refreshed:
    """Re-evaluate the arguments chosen by description in `problem`'s initial state (the
    world now): each becomes the set of objects that satisfy its condition. Raises
    InvalidGoal when one no longer fits any object, naming it in words."""
    if not isinstance(goal, ActionGoal) or not any(a.condition for a in goal.arguments):
        return Refreshed(goal)
    action = problem.domain.actions.get(goal.action)
    if action is None:
        raise InvalidGoal(f"unknown action {goal.action!r}")
    arguments: list[ArgumentChoice] = []
    changes: list[str] = []
    for param, argument in zip(action.params, goal.arguments, strict=True):
        if not argument.condition:
            arguments.append(argument)
            continue
        try:
            condition = parse_condition(
                argument.condition, problem, f"<{param.name}>", {FREE_VARIABLE: param.type}
            )
        except PddlError as error:
            raise InvalidGoal(f"{param.name}: {error}") from None
        objects = tuple(
            sorted(
                o
                for o in problem.objects_of_type(param.type)
                if holds(condition, problem.init, problem, {FREE_VARIABLE: o})
            )
        )
        if not objects:
            raise InvalidGoal(
                f"{param.name}: nothing is {argument.words or argument.formula} any more"
            )
        if objects != tuple(sorted(argument.objects)):
            changes.append(
                f"{param.name} ({argument.words or argument.formula}): "
                f"{', '.join(sorted(argument.objects))} -> {', '.join(objects)}"
            )
        arguments.append(msgspec.structs.replace(argument, objects=objects))
    refreshed = msgspec.structs.replace(goal, arguments=tuple(arguments))
    text = write_condition(resolve_goal(refreshed, problem).condition)
    return Refreshed(msgspec.structs.replace(refreshed, pddl=text), tuple(changes))
