"""The plan tree's structures are the wire's (``schemas/plantree.py``): what HPN's
``Hpn.tree`` returns is what a planner publishes on ``planner/tree``."""

from __future__ import annotations

from schemas.plantree import PlanTree, TreeLayer, TreeStep

__all__ = ["PlanTree", "TreeLayer", "TreeStep"]
