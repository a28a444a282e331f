"""HPN's plan tree: one layer per abstraction level being refined, top layer first.

Layer 0 is the most abstract plan; layer k+1 refines the current step of layer k. It is
published on `planner/tree` by a planner running HPN whenever the tree changes, for
viewers (`refplan watch --tree`); nothing decides from it.
"""

from __future__ import annotations

import msgspec

from schemas.base import Message, Topic


class TreeStep(msgspec.Struct, frozen=True, kw_only=True):
    operator: str  # e.g. "Place(cup2, slot0)"
    concrete: bool  # no precondition postponed at this layer's level
    before: tuple[str, ...] = ()  # the pre-image: what must hold for the rest of the layer
    deferred: bool = False  # the rest of the layer's task, planned when reached


class TreeLayer(msgspec.Struct, frozen=True, kw_only=True):
    level: int
    goal: tuple[str, ...]  # the layer's goal, one fluent each
    steps: tuple[TreeStep, ...] = ()
    current: int = 0  # index of the step being refined or executed


class PlanTree(Message, frozen=True, kw_only=True):
    layers: tuple[TreeLayer, ...]
    executed: int = 0  # primitives executed so far
    goal_id: str = ""


PLANNER_TREE: Topic[PlanTree, None] = Topic(
    "planner/tree", PlanTree, doc="HPN's plan tree, its layers top first, at each change"
)
