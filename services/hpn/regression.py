"""Goal regression with A* at one abstraction level.

A search node is a goal: a conjunction of fluents that must hold *before* the actions
found so far (the pre-image of the plan's suffix). The search starts from the goal and
stops at the first node whose fluents all hold in the current world (evaluated in the
now by the theory). Regressing a goal through an operator drops what it achieves,
replaces what it weakens (the theory's `regress`), fails on what it clobbers, and adds
the operator's preconditions that are not postponed at this level.

A* is optimal as long as the theory's `lower_bound` is admissible: the queue is ordered
by f = g + h (rounded to 1e-9, so that sums in another order tie), then by the longer
plan (the deeper of equal estimates first, which keeps ties from turning breadth-first),
then by the theory's rank, so ties follow the domain's preference.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass
from typing import Generic, TypeVar

from services.hpn.operators import Effect, Fluent, Operator, Theory

W = TypeVar("W")

DEFAULT_MAX_EXPANSIONS = 20_000


@dataclass(frozen=True, slots=True)
class PlanStep:
    """``operator`` with the goal that must hold before it (``before``, the pre-image
    of the rest of the plan) and the goal that holds after it (``after``)."""

    operator: Operator
    before: frozenset[Fluent]
    after: frozenset[Fluent]


@dataclass(frozen=True, slots=True)
class Plan:
    steps: tuple[PlanStep, ...]
    cost: float
    expansions: int


@dataclass(frozen=True, slots=True)
class NoPlan:
    reason: str
    expansions: int


@dataclass(slots=True)
class _Node:
    goal: frozenset[Fluent]
    cost: float
    parent: _Node | None
    depth: int
    operator: Operator | None  # the operator leading from this node to ``parent``


class Regression(Generic[W]):
    """Plans at one level for a theory and the world as it is now."""

    def __init__(self, theory: Theory[W], world: W, level: int) -> None:
        self._theory = theory
        self._world = world
        self._level = level

    def regress(self, goal: frozenset[Fluent], operator: Operator) -> frozenset[Fluent] | None:
        """The pre-image of ``goal`` under ``operator`` at this level, or None when the
        operator clobbers the goal or the result is inconsistent."""
        before: set[Fluent] = set()
        for fluent in goal:
            effect = self._theory.regress(self._world, fluent, operator)
            if effect is Effect.CLOBBERS:
                return None
            if effect is Effect.UNCHANGED:
                before.add(fluent)
            elif isinstance(effect, Fluent):
                before.add(effect)
        before.update(operator.preconditions_at(self._level))
        result = frozenset(before)
        return result if self._theory.consistent(self._world, result) else None

    def satisfied(self, goal: frozenset[Fluent]) -> bool:
        return all(self._theory.holds(self._world, fluent) for fluent in goal)

    def _successors(self, goal: frozenset[Fluent]) -> list[tuple[Operator, frozenset[Fluent]]]:
        operators: dict[Operator, None] = {}
        for fluent in sorted(goal):
            if not self._theory.holds(self._world, fluent):
                achievers = self._theory.achievers(self._world, fluent, goal, self._level)
                operators.update(dict.fromkeys(achievers))
        found = []
        for operator in sorted(operators, key=lambda o: self._theory.rank(self._world, o)):
            before = self.regress(goal, operator)
            if before is not None and before != goal:
                found.append((operator, before))
        return found

    def plan(
        self, goal: frozenset[Fluent], max_expansions: int = DEFAULT_MAX_EXPANSIONS
    ) -> Plan | NoPlan:
        if not self._theory.consistent(self._world, goal):
            return NoPlan(f"the goal is inconsistent: {_text(goal)}", 0)
        order = itertools.count()
        start = _Node(goal, 0.0, None, 0, None)
        queue: list[tuple[float, int, int, _Node]] = [
            (round(self._theory.lower_bound(self._world, goal), 9), 0, next(order), start)
        ]
        best: dict[frozenset[Fluent], float] = {goal: 0.0}
        expansions = 0
        while queue:
            _, _, _, node = heapq.heappop(queue)
            if node.cost > best.get(node.goal, float("inf")):
                continue  # a cheaper way to this goal was queued later
            if self.satisfied(node.goal):
                return Plan(_steps(node), node.cost, expansions)
            expansions += 1
            if expansions > max_expansions:
                return NoPlan(f"no plan within {max_expansions} expansions", expansions)
            for operator, before in self._successors(node.goal):
                cost = node.cost + operator.cost
                if cost >= best.get(before, float("inf")):
                    continue
                best[before] = cost
                estimate = cost + self._theory.lower_bound(self._world, before)
                child = _Node(before, cost, node, node.depth + 1, operator)
                heapq.heappush(queue, (round(estimate, 9), -child.depth, next(order), child))
        return NoPlan(f"no operator sequence reaches {_text(goal)}", expansions)


def _steps(node: _Node) -> tuple[PlanStep, ...]:
    """Forward steps from the node whose goal holds now back up to the original goal."""
    steps: list[PlanStep] = []
    while node.parent is not None and node.operator is not None:
        steps.append(PlanStep(node.operator, node.goal, node.parent.goal))
        node = node.parent
    return tuple(steps)


def _text(goal: frozenset[Fluent]) -> str:
    return " & ".join(str(fluent) for fluent in sorted(goal)) or "(nothing)"
