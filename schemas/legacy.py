"""Old wire forms that a changed type can no longer decode by itself, and their upgrades.

Rule: a field whose type became a tagged union keeps reading its first published form.
The codec calls `upgrade` only when a payload fails to decode as its type; `upgrade`
rewrites the known old forms in place (within `MAX_DEPTH` levels) and says whether it
changed anything, and the codec then decodes the upgraded payload once more.
"""

from __future__ import annotations

from typing import Any

from schemas.goals import upgrade_legacy_goal

MAX_DEPTH = 8

# field name -> upgrade of the value found under it
UPGRADES = {"goal": upgrade_legacy_goal}


def upgrade(value: Any, depth: int = 0) -> bool:
    """Upgrade every known old form inside the decoded JSON `value`; True if any was."""
    if depth > MAX_DEPTH:
        return False
    changed = False
    if isinstance(value, dict):
        for key, item in value.items():
            fix = UPGRADES.get(key)
            if fix is not None and isinstance(item, dict):
                upgraded = fix(item)
                if upgraded is not item:
                    value[key] = item = upgraded
                    changed = True
            changed |= upgrade(item, depth + 1)
    elif isinstance(value, list):
        for item in value:
            changed |= upgrade(item, depth + 1)
    return changed
