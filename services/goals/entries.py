"""What a menu shows: numbered entries under the goal so far.

Every entry has a ``kind`` (:class:`EntryKind`, the wire's enum) and a ``key``, the string
that chooses exactly that entry (see :mod:`services.goals.choices`):

- the controls ``back``, ``any`` and ``other`` have reserved keys (``:back``, ``:any``,
  ``:other``: :data:`schemas.goals.CONTROL_KEYS`). They start with ``:``, which no PDDL
  name and no vocabulary word may start with (the vocabulary loader refuses one), so no
  object label can be a key;
- an action or refinement entry's key is its label, unless the label does not single it
  out (another entry has the same label, or it is all digits, which reads as an index):
  then its index.
"""

from __future__ import annotations

from dataclasses import dataclass

from schemas.goals import CONTROL_KEY_PREFIX, CONTROL_KEYS, EntryKind
from services.goals.references import Reference
from services.goals.world import Mask

__all__ = [
    "ANY_KEY",
    "ANY_LABEL",
    "BACK_KEY",
    "BACK_LABEL",
    "CONTROLS",
    "CONTROL_PREFIX",
    "OTHER_KEY",
    "OTHER_LABEL",
    "Entry",
    "EntryKind",
    "Menu",
    "entry_key",
]

BACK_LABEL = "back"
ANY_LABEL = "any"
OTHER_LABEL = "other"

CONTROL_PREFIX = CONTROL_KEY_PREFIX
CONTROLS = CONTROL_KEYS
"""The controls and their reserved keys (the wire's)."""
BACK_KEY = CONTROLS[EntryKind.BACK]
ANY_KEY = CONTROLS[EntryKind.ANY]
OTHER_KEY = CONTROLS[EntryKind.OTHER]


@dataclass(frozen=True, slots=True, eq=False)
class Entry:
    """One menu line. ``formula`` is the reference the entry leads to, ``words`` the same
    in words, ``objects`` the names it denotes among the candidates (sorted), ``key`` the
    string that chooses it (module docstring)."""

    index: int
    kind: EntryKind
    label: str
    formula: str
    words: str
    objects: tuple[str, ...]
    reference: Reference | None = None
    mask: Mask | None = None
    action: str | None = None
    key: str = ""

    @property
    def is_control(self) -> bool:
        return self.kind in CONTROLS


@dataclass(frozen=True, slots=True)
class Menu:
    """What the user sees: the goal so far on top, then numbered entries."""

    title: str
    formula: str
    entries: tuple[Entry, ...]
    complete: bool

    def labels(self) -> tuple[str, ...]:
        return tuple(e.label for e in self.entries)


def entry_key(entry: Entry, entries: tuple[Entry, ...]) -> str:
    """The key of ``entry`` among ``entries`` (module docstring)."""
    control = CONTROLS.get(entry.kind)
    if control is not None:
        return control
    label = entry.label
    shared = any(e is not entry and not e.is_control and e.label == label for e in entries)
    readable = label == label.strip() and label and not label.isdigit()
    if shared or not readable or label.startswith(CONTROL_PREFIX):
        return str(entry.index)
    return label
