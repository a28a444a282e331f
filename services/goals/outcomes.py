"""What a rebase did to each choice of a session (see ``GoalMenu.rebase``).

One outcome per parameter the user had chosen for, in parameter order, or a single
:class:`ActionImpossible` when the action itself has no reachable instance any more.
Objects are listed in sorted order.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ChoiceKept:
    """Every chosen object is still a candidate."""

    parameter: str
    objects: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ChoiceNarrowed:
    """Some chosen objects are no longer candidates; the rest are kept."""

    parameter: str
    objects: tuple[str, ...]
    lost: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ChoiceImpossible:
    """None of the chosen objects is a candidate any more; the parameter starts afresh."""

    parameter: str
    lost: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ActionImpossible:
    """The action has no relaxed-reachable instance: the session is back at the root."""

    action: str


RebaseOutcome = ChoiceKept | ChoiceNarrowed | ChoiceImpossible | ActionImpossible


@dataclass(frozen=True, slots=True)
class RebaseReport:
    """All outcomes of one rebase; ``ok`` when no choice was lost entirely."""

    outcomes: tuple[RebaseOutcome, ...]

    @property
    def impossible(self) -> tuple[ChoiceImpossible | ActionImpossible, ...]:
        return tuple(o for o in self.outcomes if isinstance(o, ChoiceImpossible | ActionImpossible))

    @property
    def ok(self) -> bool:
        return not self.impossible
