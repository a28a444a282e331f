"""How many menu steps a target goal takes: with the greedy menu, and at best.

Steps
    A step is one selection in the menu: the action, an entry (``other`` included),
    ``any`` or ``back``. Arguments the menu settles by itself (one candidate, a parameter
    the effects never mention, candidates no partition splits) cost nothing. An optimal
    user never takes ``back`` (it returns to a menu already seen, so a path using it is
    never shortest).

Targets
    A target is an action and, per parameter name (without ``?``), the accepted objects,
    or None when any object will do (the shape of ``services.scenarios``'
    ``TargetGoal``). An argument is settled acceptably when its final set ``S`` is
    non-empty and ``S ⊆ accepted``; a set no partition splits also counts when it merely
    meets ``accepted`` (no menu can tell its objects apart, so none could do better).
    ``any`` settles the current set, so it is the last step of an argument whose set is
    already inside the accepted objects.

What "optimal" ranges over
    :func:`optimal_steps` lets every menu along the path offer, independently, any
    partition the menu could offer there (every option :meth:`Partitioner.options`
    returns for that candidate set, i.e. within ``max_entries``), and takes the best one
    for this target: it is the fewest steps over all menu trees built from the offerable
    partitions, for this target alone. :func:`greedy_steps` uses the menu's own choice,
    the best-scoring partition, at every step; the user still takes the best entry.
    Both search breadth-first over candidate sets (the conjunctions reached), memoising
    sets already seen, so both are exact shortest paths.

Two yardsticks
    :func:`optimal_steps` is an oracle: its menus may specialise to the target, so no
    menu that does not know the target can match it on every goal. The fair yardstick
    for such a menu is the one menu tree per argument that minimises the mean steps over
    all its candidates (:func:`tree_steps`, :func:`tree_goal_steps`): averaged over the
    targets, greedy can only be above it, by how much measures the greedy choice.

Whole goals
    Parameters are refined in the menu's order and each is optimised in turn given the
    sets chosen for the earlier ones; among equally short ways to settle a parameter the
    first found (menu order) is kept. So the goal count is exact per parameter; it is
    exact for the whole goal whenever the later parameters' candidates do not depend on
    which acceptable set an earlier one ended with (as in every household task).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from services.goals.goal import effect_parameters
from services.goals.menu import GoalMenu
from services.goals.partitions import Partitioner
from services.goals.trees import TreeSteps, mean_tree_steps, tree_steps
from services.goals.world import Mask, ObjectSet

__all__ = [  # the tree view is re-exported: it is one of the two yardsticks
    "StepCount",
    "Target",
    "TargetLike",
    "TreeSteps",
    "argument_steps",
    "greedy_steps",
    "mean_tree_steps",
    "optimal_steps",
    "tree_goal_steps",
    "tree_steps",
]


class TargetLike(Protocol):
    @property
    def action(self) -> str: ...

    @property
    def arguments(self) -> Mapping[str, Collection[str] | None]: ...


@dataclass(frozen=True, slots=True)
class Target:
    action: str
    arguments: Mapping[str, Collection[str] | None]


@dataclass(frozen=True, slots=True)
class StepCount:
    """Steps to reach a target: None when the menu cannot reach it at all."""

    steps: int | None
    per_parameter: tuple[tuple[str, int], ...] = ()
    reason: str = ""

    @property
    def reachable(self) -> bool:
        return self.steps is not None


def greedy_steps(menu: GoalMenu, target: TargetLike) -> StepCount:
    """Steps with the menu as it is: the best-scoring partition at every node."""
    return _goal_steps(menu, target, greedy=True)


def optimal_steps(menu: GoalMenu, target: TargetLike) -> StepCount:
    """Steps with the best offerable partition at every node for this target."""
    return _goal_steps(menu, target, greedy=False)


def argument_steps(
    partitioner: Partitioner, candidates: Mask, accepted: Mask | None, greedy: bool
) -> tuple[int, Mask] | None:
    """Fewest steps to settle one argument from ``candidates`` on an acceptable set, and
    that set; None if no acceptable set can be reached. ``accepted`` None: anything."""
    search = _ArgumentSearch(partitioner, accepted, greedy)
    return search.run(candidates)


# --- one argument -------------------------------------------------------------------------


class _ArgumentSearch:
    def __init__(self, partitioner: Partitioner, accepted: Mask | None, greedy: bool) -> None:
        self.partitioner = partitioner
        self.accepted = accepted
        self.greedy = greedy

    def terminal(self, node: Mask) -> bool:
        return int(np.count_nonzero(node)) <= 1 or not self.partitioner.options(node)

    def inside(self, node: Mask) -> bool:
        return self.accepted is None or not (node & ~self.accepted).any()

    def meets(self, node: Mask) -> bool:
        return self.accepted is None or bool((node & self.accepted).any())

    def settled_ok(self, node: Mask) -> bool:
        """A terminal node that is acceptable (see the module rules)."""
        if int(np.count_nonzero(node)) <= 1:
            return self.inside(node) and bool(node.any())
        return self.meets(node)

    def children(self, node: Mask) -> Iterator[Mask]:
        options = self.partitioner.options(node)
        if self.greedy:
            options = options[:1]
        for option in options:
            partition = self.partitioner.materialize(option, node)
            for part in partition.parts:
                yield part.mask
            if partition.has_other:
                yield partition.other

    def run(self, start: Mask) -> tuple[int, Mask] | None:
        if self.terminal(start):
            return (0, start) if self.settled_ok(start) else None
        frontier = [start]
        seen = {np.packbits(start).tobytes()}
        steps = 0
        while frontier:
            # One more step from every node at the current distance.
            for node in frontier:
                if self.inside(node):
                    return steps + 1, node
            following: list[Mask] = []
            for node in frontier:
                for child in self.children(node):
                    if not self.meets(child):
                        continue
                    key = np.packbits(child).tobytes()
                    if key in seen:
                        continue
                    seen.add(key)
                    if self.terminal(child):
                        if self.settled_ok(child):
                            return steps + 1, child
                        continue
                    following.append(child)
            frontier = following
            steps += 1
        return None


# --- whole goals --------------------------------------------------------------------------


def _goal_steps(menu: GoalMenu, target: TargetLike, greedy: bool) -> StepCount:
    def refine(name: str, candidates: ObjectSet, wanted: frozenset[str] | None) -> Stepped:
        accepted = None if wanted is None else menu.world.objects(wanted).mask
        found = argument_steps(menu.partitioner, candidates.mask, accepted, greedy)
        if found is None:
            return f"no acceptable {name} can be chosen"
        steps, final = found
        return steps, frozenset(menu.world.wrap(final).names())

    return _walk_goal(menu, target, refine)


Stepped = tuple[int, frozenset[str]] | str
"""An argument's steps and the set its refinement ends with, or why it cannot be done."""


def _walk_goal(
    menu: GoalMenu,
    target: TargetLike,
    refine: Callable[[str, ObjectSet, frozenset[str] | None], Stepped],
) -> StepCount:
    """Count a target goal parameter by parameter, in menu order: choosing the action is
    one step; a parameter the effects do not mention is left to the planner and costs
    nothing (it only needs an accepted object to be reachable); the others cost what
    `refine` says, and the later parameters' candidates follow from the set it ends with."""
    domain = menu.problem.domain
    if target.action not in domain.actions:
        return StepCount(None, reason=f"unknown action {target.action!r}")
    if target.action not in menu.actions():
        return StepCount(None, reason=f"action {target.action!r} has no reachable instance")
    action = domain.actions[target.action]
    mentioned = effect_parameters(domain, action)
    world = menu.world
    chosen: list[frozenset[str] | None] = [None] * len(action.params)
    total = 1
    per_parameter: list[tuple[str, int]] = []
    for index, param in enumerate(action.params):
        name = param.name.lstrip("?")
        wanted = target.arguments.get(name)
        candidates = world.objects(menu.reach.candidates(target.action, index, chosen))
        if param.name not in mentioned:
            if wanted is not None and not (candidates & world.objects(wanted)):
                return StepCount(None, tuple(per_parameter), f"no accepted {name} is reachable")
            per_parameter.append((name, 0))
            continue
        outcome = refine(name, candidates, None if wanted is None else frozenset(wanted))
        if isinstance(outcome, str):
            return StepCount(None, tuple(per_parameter), outcome)
        steps, leaf = outcome
        total += steps
        per_parameter.append((name, steps))
        chosen[index] = leaf
    return StepCount(total, tuple(per_parameter))


def tree_goal_steps(menu: GoalMenu, target: TargetLike, greedy: bool = False) -> StepCount:
    """Steps to a target goal in one menu tree per argument: the tree that minimises the
    mean steps over all of that argument's candidates (``greedy=False``), or the greedy
    tree. This is the fair yardstick for a menu that cannot know the target: averaged
    over every target, the optimal tree's count is never above the greedy one, while a
    single target may sit deeper in it.

    Per parameter (in menu order, as :func:`optimal_steps`): settled ones cost nothing;
    ``None`` (any object) costs the one ``any`` step; otherwise the shallowest accepted
    object's depth, and the later parameters' candidates follow from its leaf set.
    """

    def refine(name: str, candidates: ObjectSet, wanted: frozenset[str] | None) -> Stepped:
        terminal = len(candidates) <= 1 or not menu.partitioner.options(candidates.mask)
        if wanted is None:
            return (0 if terminal else 1), frozenset(candidates.names())
        tree = menu.index.trees.tree_steps(candidates.mask, greedy)
        reachable = sorted((tree.depths[o], o) for o in wanted if o in tree.depths)
        if not reachable:
            return f"no accepted {name} is reachable"
        steps, best = reachable[0]
        return steps, frozenset(tree.leaves[best])

    return _walk_goal(menu, target, refine)
