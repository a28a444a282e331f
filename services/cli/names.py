"""Names the user typed that the world or the domain does not know: what to say.

Rules
    - A suggestion is the closest known names by `difflib` similarity (at most three, at
      least 0.6 alike, ties in name order), or, failing that, the known names that start with what was typed
      (`cup` -> cup1, cup2).
    - The list of known names is sorted and cut after `SHOWN` names ("... and 37 more"):
      a world of 10,000 objects must not fill the screen.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

SHOWN = 12
_MAX_SUGGESTIONS = 3
_CUTOFF = 0.6


def suggestions(name: str, known: Iterable[str]) -> list[str]:
    """The known names `name` was probably meant to be, best first."""
    names = sorted(set(known))
    matcher = difflib.SequenceMatcher(b=name)
    scored = []
    for candidate in names:
        matcher.set_seq1(candidate)
        if matcher.ratio() >= _CUTOFF:
            scored.append((-matcher.ratio(), candidate))
    if scored:
        return [candidate for _, candidate in sorted(scored)[:_MAX_SUGGESTIONS]]
    lowered = name.lower()
    return [n for n in names if lowered and n.lower().startswith(lowered)][:_MAX_SUGGESTIONS]


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """`did you mean cup1?` (or `cup1 or cup2?`), "" without a suggestion."""
    found = suggestions(name, known)
    return f"did you mean {' or '.join(found)}?" if found else ""


def known_list(known: Iterable[str]) -> str:
    """`a, b, c` sorted, cut after SHOWN names; `none` when empty."""
    names = sorted(set(known))
    if not names:
        return "none"
    shown = ", ".join(names[:SHOWN])
    return shown + (f", ... and {len(names) - SHOWN} more" if len(names) > SHOWN else "")


def unknown(kind: str, name: str, known: Iterable[str]) -> str:
    """`unknown object 'cup2' (did you mean cup1?; known: cup1, dining-table, ...)`."""
    names = sorted(set(known))
    hint = did_you_mean(name, names)
    return f"unknown {kind} {name!r} ({hint + '; ' if hint else ''}known: {known_list(names)})"
