"""The plan tree as a msgspec structure: one layer per abstraction level being refined.

Layer 0 is the most abstract plan; layer k+1 refines the current step of layer k. It is
what a viewer shows and what would go on the wire (a ``planner/tree`` topic) once the
planner service runs HPN.
"""

from __future__ import annotations

import msgspec


class TreeStep(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    operator: str
    concrete: bool  # no precondition postponed at this layer's level
    before: tuple[str, ...]  # the pre-image: what must hold for the rest of the layer
    deferred: bool = False  # the rest of the layer's task, planned when reached


class TreeLayer(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    level: int
    goal: tuple[str, ...]
    steps: tuple[TreeStep, ...]
    current: int  # index of the step being refined or executed


class PlanTree(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    layers: tuple[TreeLayer, ...]
    executed: int  # primitives executed so far

    def text(self) -> str:
        """An indented outline, the current step of each layer marked with '>'."""
        lines: list[str] = []
        for layer in self.layers:
            indent = "  " * layer.level
            lines.append(f"{indent}level {layer.level}: {' & '.join(layer.goal)}")
            for index, step in enumerate(layer.steps):
                mark = ">" if index == layer.current else " "
                kind = " (deferred)" if step.deferred else "" if step.concrete else " (abstract)"
                lines.append(f"{indent} {mark} {step.operator}{kind}")
        return "\n".join(lines)
