"""The kb's one exception root and its precise kinds; the service maps each kind to an
error code by its type, never by its text."""

from __future__ import annotations


class KbError(ValueError):
    """An update, query or input the kb refuses; the message names the bad value and why."""


class InvalidFact(KbError):
    """A fact the domain cannot express: unknown predicate, function or object, wrong arity,
    an argument or a fluent's value of the wrong type."""


class ForbiddenChange(KbError):
    """A well-formed change to a state the domain's meaning forbids: a static fact (one no
    action can change) added or removed, a fluent left without a value."""


class StaleUpdate(KbError):
    """An update based on a revision that is no longer the current one."""


class FutureStamp(KbError):
    """An input stamped further ahead of the sim time the kb knows than it allows."""


class InvalidSkill(KbError):
    """A skill event the action model cannot interpret (unknown action, bad arguments)."""


class JournalWriteError(KbError):
    """The journal could not be written (disk full, ...): the update was not made."""
