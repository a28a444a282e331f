"""Which entry of a menu a choice means.

A choice is an :class:`Entry` of the menu, an index, a key or a label, tried in this
order, the first rule that applies deciding:

1. an :class:`Entry`: it must be on the menu;
2. an ``int`` or a string of digits: the entry at that index;
3. a string starting with ``:``: the control with that reserved key (``:back``, ``:any``,
   ``:other``); nothing else, so a control is always reachable whatever objects are
   called;
4. a label of an action or refinement entry, exactly (objects are chosen by label: in a
   world with an object called ``back``, ``back`` chooses the object);
5. a control's label (``back``, ``any``, ``other``) or the short forms ``b`` and ``a``,
   when no entry of rule 4 has that label;
6. as 4, then 5, ignoring case (or with ``-`` for spaces).

Two entries matching at the same rule make the choice ambiguous. Every failure raises
:class:`ChoiceError` with the choice, the reason and the valid entries
(``index:label``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from services.goals.entries import (
    ANY_LABEL,
    BACK_LABEL,
    CONTROL_PREFIX,
    CONTROLS,
    Entry,
)
from services.goals.errors import ChoiceError

SHORT_FORMS = {"b": BACK_LABEL, "a": ANY_LABEL}


def resolve(entries: Sequence[Entry], choice: int | str | Entry) -> Entry:
    """The entry ``choice`` means (module docstring)."""
    valid = [f"{e.index}:{e.label}" for e in entries]
    if isinstance(choice, Entry):
        if choice in entries:
            return choice
        raise ChoiceError(choice.label, valid, "entry is not on the current menu")
    if isinstance(choice, int) or choice.strip().isdigit():
        index = int(choice)
        if 0 <= index < len(entries):
            return entries[index]
        raise ChoiceError(str(choice), valid, "no entry with this index")
    text = choice.strip()
    if text.startswith(CONTROL_PREFIX):
        for entry in entries:
            if CONTROLS.get(entry.kind) == text:
                return entry
        keys = ", ".join(CONTROLS[e.kind] for e in entries if e.is_control) or "none"
        raise ChoiceError(text, valid, f"no control with this key (here: {keys})")
    objects = [e for e in entries if not e.is_control]
    controls = [e for e in entries if e.is_control]
    loose = text.lower()
    rules: list[Callable[[Entry], bool]] = [
        lambda e: e.label == text,
        lambda e: e.label == SHORT_FORMS.get(text, text),
        lambda e: e.label.lower() == loose or e.label.replace(" ", "-") == text,
        lambda e: e.label.lower() == SHORT_FORMS.get(loose, loose),
    ]
    for rule, among in zip(rules, (objects, controls, objects, controls), strict=True):
        matches = [e for e in among if rule(e)]
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise ChoiceError(text, valid, "label is ambiguous, choose by index")
    raise ChoiceError(text, valid)
