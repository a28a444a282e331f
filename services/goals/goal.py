"""A goal formulated in the menus: the action, each argument's objects and how they were
referred to, and its compilation (see :mod:`services.world.goal_condition`)."""

from __future__ import annotations

from dataclasses import dataclass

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


__all__ = [
    "ActionGoal",
    "CompiledGoal",
    "GoalArgument",
    "choice_predicate",
    "compile_goal",
    "effect_parameters",
]
