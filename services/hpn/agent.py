"""HPN: refine the plan tree depth-first, execute each primitive as soon as it is
concrete, and monitor every layer against the world after each primitive and on any
world change.

Monitoring, top-down from layer 0: a layer whose goal holds is done (it and the layers
under it are dropped); otherwise the layer moves to its latest step whose pre-image holds
(which skips steps someone else did, or goes back to steps that were undone), dropping
the layers under it when that step changes. A layer none of whose pre-images holds is
replanned (at its level, for its goal) and the layers under it are dropped: the layers
above still hold, so only this one is redone. When the same subgoal at the same level
is planned twice with no primitive executed in between, refining is looping and the
whole tree is replanned from the top goal; when that happens twice, HPN is stuck.

A deferred step (the rest of a layer's task, left unplanned) that becomes current has
its layer planned again, at its level and for its goal, from the world as it is now.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generic, TypeVar

from services.hpn.operators import Fluent, Operator, Theory
from services.hpn.regression import DEFAULT_MAX_EXPANSIONS, NoPlan, PlanStep, Regression
from services.hpn.tree import PlanTree, TreeLayer, TreeStep

W = TypeVar("W")

_MAX_ROUNDS = 1000  # monitor/refine rounds in one decision: a bound on a buggy theory


@dataclass(frozen=True, slots=True)
class Execute:
    operator: Operator


@dataclass(frozen=True, slots=True)
class Done:
    pass


@dataclass(frozen=True, slots=True)
class Stuck:
    reason: str


Decision = Execute | Done | Stuck


@dataclass(slots=True)
class _Layer:
    level: int
    goal: frozenset[Fluent]
    steps: tuple[PlanStep, ...]
    index: int = 0


@dataclass(slots=True)
class HpnStats:
    plans: dict[int, int] = field(default_factory=dict)  # planning calls per level
    replans: dict[int, int] = field(default_factory=dict)  # monitor-triggered, per level
    restarts: int = 0  # back to the top after a loop
    expansions: int = 0
    executed: int = 0


class Hpn(Generic[W]):
    def __init__(
        self,
        theory: Theory[W],
        goal: frozenset[Fluent],
        finest_level: int,
        max_expansions: int = DEFAULT_MAX_EXPANSIONS,
    ) -> None:
        self._theory = theory
        self._goal = goal
        self._finest = finest_level
        self._max_expansions = max_expansions
        self._layers: list[_Layer] = []
        self._planned_since_action: set[tuple[int, frozenset[Fluent]]] = set()
        self._restarted_since_action = False
        self.stats = HpnStats()

    @property
    def goal(self) -> frozenset[Fluent]:
        return self._goal

    def set_goal(self, goal: frozenset[Fluent]) -> None:
        """A new task goal (e.g. the set of cups changed): the tree is planned anew."""
        if goal != self._goal:
            self._goal = goal
            self._layers.clear()

    def executed(self, operator: Operator) -> None:
        """The caller ran ``operator`` (successfully or not): loops are judged anew."""
        self.stats.executed += 1
        self._planned_since_action.clear()
        self._restarted_since_action = False

    def decide(self, world: W) -> Decision:
        """The next primitive to run in ``world``, Done, or Stuck with the reason."""
        for _ in range(_MAX_ROUNDS):
            if not self._layers:
                stuck = self._plan(world, 0, self._goal)
                if stuck is not None:
                    return stuck
            verdict = self._monitor(world)
            if verdict is not None:
                return verdict
            layer = self._layers[-1]
            if layer.index >= len(layer.steps):
                continue  # an empty plan: the monitor finds its goal holds next round
            operator = layer.steps[layer.index].operator
            if operator.concrete_at(layer.level):
                if operator.primitive:
                    return Execute(operator)
                if operator.deferred:
                    self._layers.pop()  # the steps before it are done: its pre-image holds
                    stuck = self._plan(world, layer.level, layer.goal)
                    if stuck is not None:
                        return stuck
                    continue
                return Stuck(f"{operator} is concrete at level {layer.level} but not primitive")
            if layer.level >= self._finest:
                return Stuck(f"{operator} still postpones preconditions at the finest level")
            stuck = self._plan(
                world, self._next_level(layer, operator), layer.steps[layer.index].after
            )
            if stuck is not None:
                return stuck
        return Stuck(f"no decision after {_MAX_ROUNDS} monitor/refine rounds")

    def tree(self) -> PlanTree:
        return PlanTree(
            layers=tuple(
                TreeLayer(
                    level=layer.level,
                    goal=_texts(layer.goal),
                    steps=tuple(
                        TreeStep(
                            operator=str(step.operator),
                            concrete=step.operator.concrete_at(layer.level),
                            before=_texts(step.before),
                            deferred=step.operator.deferred,
                        )
                        for step in layer.steps
                    ),
                    current=layer.index,
                )
                for layer in self._layers
            ),
            executed=self.stats.executed,
        )

    def _next_level(self, layer: _Layer, operator: Operator) -> int:
        """The next level at which ``operator`` has preconditions to consider."""
        waiting = [p.level for p in operator.preconditions if p.level > layer.level]
        return min(min(waiting, default=layer.level + 1), self._finest)

    def _monitor(self, world: W) -> Decision | None:
        """Check each layer top-down; None when the deepest layer's current step stands."""
        regression = Regression(self._theory, world, 0)
        for depth, layer in enumerate(self._layers):
            if regression.satisfied(layer.goal):
                del self._layers[depth:]
                return Done() if depth == 0 else None
            latest = next(
                (
                    i
                    for i in range(len(layer.steps) - 1, -1, -1)
                    if regression.satisfied(layer.steps[i].before)
                ),
                None,
            )
            if latest is None:
                del self._layers[depth:]
                self.stats.replans[layer.level] = self.stats.replans.get(layer.level, 0) + 1
                stuck = self._plan(world, layer.level, layer.goal)
                return stuck  # None: the new layer is refined next round
            if latest != layer.index:
                layer.index = latest
                del self._layers[depth + 1 :]
                return None
        return None

    def _plan(self, world: W, level: int, goal: frozenset[Fluent]) -> Stuck | None:
        key = (level, goal)
        if key in self._planned_since_action:
            if self._restarted_since_action:
                return Stuck(
                    "went back to the top goal twice with no action in between, "
                    f"last looping at level {level} on {' & '.join(_texts(goal))}"
                )
            self._restarted_since_action = True
            self.stats.restarts += 1
            self._layers.clear()
            self._planned_since_action.clear()
            level, goal, key = 0, self._goal, (0, self._goal)
        self._planned_since_action.add(key)
        self.stats.plans[level] = self.stats.plans.get(level, 0) + 1
        plan = Regression(self._theory, world, level).plan(goal, self._max_expansions)
        self.stats.expansions += plan.expansions
        if isinstance(plan, NoPlan):
            return Stuck(f"level {level}: {plan.reason}")
        self._layers.append(_Layer(level, goal, plan.steps))
        return None


def _texts(fluents: frozenset[Fluent]) -> tuple[str, ...]:
    return tuple(str(fluent) for fluent in sorted(fluents))
