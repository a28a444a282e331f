"""A session's position in the menus: one :class:`Frame` per menu on its stack.

A frame is the action chosen (None at the action menu) and the parameters opened so
far, in order, each an :class:`Argument`: its reference, its candidates and why it is
settled, or None for the one being refined (the first unsettled one, ``current``).
Frames are immutable: a choice builds a new frame, so going back restores exactly the
previous one.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from services.goals.references import Reference
from services.goals.world import ObjectSet


class Settled(Enum):
    """Why a parameter needs no more refinement."""

    OPEN = "open"  # the action's effects never mention it: left to the planner
    AUTO = "auto"  # one candidate: filled without asking
    UNIQUE = "unique"  # refined down to one object
    EXHAUSTED = "exhausted"  # no partition splits its candidates
    ANY = "any"  # the user accepted every candidate


@dataclass(frozen=True, slots=True, eq=False)
class Argument:
    """A parameter's state in a frame: its reference, candidates, why it is settled
    (None while it is being refined) and whether the user has made a choice for it."""

    index: int
    parameter: str
    type_name: str
    reference: Reference
    candidates: ObjectSet
    settled: Settled | None
    refined: bool = False


@dataclass(frozen=True, slots=True, eq=False)
class Frame:
    action: str | None
    arguments: tuple[Argument, ...]

    @property
    def current(self) -> Argument | None:
        """The argument being refined: the first one not settled."""
        for argument in self.arguments:
            if argument.settled is None:
                return argument
        return None

    @property
    def complete(self) -> bool:
        """An action is chosen and no argument is left to refine."""
        return self.action is not None and self.current is None


ROOT = Frame(None, ())
"""The action menu's frame, at the bottom of every stack."""
