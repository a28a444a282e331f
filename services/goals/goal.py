"""A goal formulated in the menus: the action, each argument's objects and how they were
referred to, and its compilation (see :mod:`services.world.goal_condition`).

:func:`formulate` reads it off a complete frame. Its ``bindings`` list the argument tuples
that are relaxed-reachable instances, when there are at most ``binding_limit`` of them
and of tuples to check; otherwise only ``binding_count`` is given.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from services.goals.frames import Frame, Settled
from services.goals.reachability import Reachability
from services.goals.words import Describer
from services.pddl.compile import CompiledTask
from services.pddl.model import Problem
from services.world.goal_condition import (
    CompiledGoal,
    choice_predicate,
    compile_goal,
    effect_parameters,
)


@dataclass(frozen=True, slots=True)
class GoalArgument:
    """One parameter of a goal: its acceptable objects and how they were referred to."""

    parameter: str
    type_name: str
    objects: tuple[str, ...]
    formula: str
    words: str
    open: bool = False  # never refined: the effects do not mention the parameter


@dataclass(frozen=True, slots=True)
class ActionGoal:
    action: str
    arguments: tuple[GoalArgument, ...]
    compiled: CompiledGoal
    binding_count: int
    bindings: tuple[tuple[str, ...], ...] | None  # None when there are too many to list

    @property
    def pddl(self) -> str:
        return self.compiled.pddl

    def task(self, problem: Problem) -> CompiledTask:
        return self.compiled.task(problem)


def formulate(
    problem: Problem,
    frame: Frame,
    reach: Reachability,
    describer: Describer,
    binding_limit: int,
) -> ActionGoal:
    """The goal of a complete frame (module docstring)."""
    assert frame.complete and frame.action is not None
    action = problem.domain.actions[frame.action]
    sets = [a.candidates.names() for a in frame.arguments]
    arguments = tuple(
        GoalArgument(
            a.parameter,
            a.type_name,
            a.candidates.names(),
            a.reference.formula(),
            describer.reference(a.reference, len(a.candidates), a.candidates.mask),
            a.settled is Settled.OPEN,
        )
        for a in frame.arguments
    )
    compiled = compile_goal(problem, action, sets)
    chosen = [frozenset(s) for s in sets]
    count = reach.instance_count(frame.action, chosen, None)
    product = math.prod(len(s) for s in sets)
    bindings: tuple[tuple[str, ...], ...] | None = None
    if count <= binding_limit and product <= binding_limit:
        # Every tuple of the product is an instance when the counts agree; otherwise
        # each tuple is checked (at most binding_limit queries).
        bindings = tuple(
            b
            for b in itertools.product(*sets)
            if count == product or reach.has_instance(frame.action, [frozenset({o}) for o in b])
        )
    return ActionGoal(frame.action, arguments, compiled, count, bindings)


__all__ = [
    "ActionGoal",
    "CompiledGoal",
    "GoalArgument",
    "choice_predicate",
    "compile_goal",
    "effect_parameters",
    "formulate",
]
