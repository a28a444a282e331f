"""The exceptions of goal formulation: one root, a subclass per kind of fault."""

from __future__ import annotations

from collections.abc import Sequence


class GoalsError(Exception):
    """Root of every error this package raises on purpose."""


class VocabularyError(GoalsError):
    """A vocabulary file is malformed: names the file, the key path and the bad value."""

    def __init__(self, file: str, key: str, message: str) -> None:
        super().__init__(f"{file}: {key}: {message}")
        self.file = file
        self.key = key
        self.message = message


class ChoiceError(GoalsError):
    """A menu choice that is not one of the current entries (or not allowed now)."""

    def __init__(self, choice: str, valid: Sequence[str], reason: str = "no such entry") -> None:
        shown = ", ".join(valid) if valid else "(none)"
        super().__init__(f"{reason}: {choice!r}; valid entries: {shown}")
        self.choice = choice
        self.valid = tuple(valid)
        self.reason = reason


class SessionError(GoalsError):
    """An operation the session's current phase does not allow (``goal()`` before the
    goal is complete, ``any`` in the action menu)."""
