"""Whole menu trees over one argument's candidates: the decision-tree view of a menu.

One tree serves every target: each node is a candidate set, its children the parts of
the partition offered there (``other`` included), and a target's depth is the number of
selections that single it out. :func:`tree_steps` gives the greedy tree (the
best-scoring partition at every node, what the menu shows) or the tree minimising the
mean depth over all candidates (every object an equally likely target).

:class:`TreeMemo` remembers trees per candidate set for one partitioner (one world); it
lives in the world's :class:`~services.goals.indexes.StateIndex`, so every menu on that
world shares it and it dies with the world.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from services.goals.partitions import Partitioner
from services.goals.world import Mask


@dataclass(frozen=True, slots=True)
class TreeSteps:
    """A whole menu tree over one argument's candidates: the mean steps over all targets
    and each target's own depth (object name -> steps)."""

    mean: float
    depths: Mapping[str, int]
    leaves: Mapping[str, tuple[str, ...]] = field(default_factory=dict)


def mean_tree_steps(partitioner: Partitioner, candidates: Mask, greedy: bool) -> float:
    """The mean of :func:`tree_steps`."""
    return tree_steps(partitioner, candidates, greedy).mean


def tree_steps(partitioner: Partitioner, candidates: Mask, greedy: bool) -> TreeSteps:
    """Steps to single out each candidate (every object of ``candidates`` an equally
    likely target), in the greedy menu tree or in the menu tree that minimises the mean.

    This is the decision-tree view of the menu: one tree serves every target, so unlike
    :func:`optimal_steps` the optimal tree cannot specialise to a target, and a single
    target may sit deeper in it than in the greedy tree (only the mean is minimal). A
    target reaches a leaf when its set is terminal (one object, or nothing splits it).
    In a partition whose entries overlap, a target follows the first entry holding it
    (menu order), and the subtree below an entry serves just the targets routed to it;
    the memo is keyed on (set, routed targets), so the minimum is exact under that rule.
    """
    total = int(np.count_nonzero(candidates))
    world = partitioner.world
    if total == 0:
        return TreeSteps(0.0, {})
    memo: dict[tuple[bytes, bytes], tuple[int, object]] = {}

    def routes(node: Mask, routed: Mask, option: object) -> list[tuple[Mask, Mask]]:
        partition = partitioner.materialize(option, node)  # type: ignore[arg-type]
        remaining = routed.copy()
        result = []
        for part in (*[p.mask for p in partition.parts], partition.other):
            here = part & remaining
            remaining &= ~part
            if here.any():
                result.append((part, here))
        return result

    def cost(node: Mask, routed: Mask) -> int:
        key = (np.packbits(node).tobytes(), np.packbits(routed).tobytes())
        if key in memo:
            return memo[key][0]
        options = partitioner.options(node) if np.count_nonzero(node) > 1 else []
        if greedy:
            options = options[:1]
        best: tuple[int, object] = (0, None)
        for option in options:
            steps = 0
            for part, here in routes(node, routed, option):
                steps += int(np.count_nonzero(here)) + cost(part, here)
                if best[1] is not None and steps >= best[0]:
                    break
            if best[1] is None or steps < best[0]:
                best = (steps, option)
        memo[key] = best
        return best[0]

    mean = cost(candidates, candidates) / total
    depths: dict[str, int] = {}
    leaves: dict[str, tuple[str, ...]] = {}
    stack = [(candidates, candidates, 0)]
    while stack:
        node, routed, depth = stack.pop()
        option = memo[(np.packbits(node).tobytes(), np.packbits(routed).tobytes())][1]
        if option is None:
            leaf = world.wrap(node).names()
            for name in world.wrap(routed).names():
                depths[name] = depth
                leaves[name] = leaf
            continue
        stack.extend((part, here, depth + 1) for part, here in routes(node, routed, option))
    return TreeSteps(mean, dict(sorted(depths.items())), dict(sorted(leaves.items())))


class TreeMemo:
    """:func:`tree_steps` of one partitioner, remembered per candidate set and mode."""

    def __init__(self, partitioner: Partitioner) -> None:
        self.partitioner = partitioner
        self._trees: dict[tuple[bytes, bool], TreeSteps] = {}

    def tree_steps(self, candidates: Mask, greedy: bool) -> TreeSteps:
        key = (np.packbits(candidates).tobytes(), greedy)
        tree = self._trees.get(key)
        if tree is None:
            tree = self._trees[key] = tree_steps(self.partitioner, candidates, greedy)
        return tree
