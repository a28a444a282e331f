"""The exceptions of the PDDL library: one root, a subclass per kind of fault.

Every error raised while reading a file carries the :class:`Location` of the offending
token, and its message starts with ``file:line:column:`` so editors and terminals can jump
to it. Errors about programmatically built objects (a goal handed to the compiler, say)
have no location and start with the message itself.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Location:
    """A position in a source text; line and column count from 1."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class PddlError(Exception):
    """Root of every error this library raises on purpose."""

    def __init__(self, message: str, location: Location | None = None) -> None:
        super().__init__(f"{location}: {message}" if location else message)
        self.message = message
        self.location = location


class PddlSyntaxError(PddlError):
    """The text is not a well-formed PDDL expression (parentheses, section layout)."""


class PddlSemanticError(PddlError):
    """The text is well formed but means nothing consistent: an unknown name, a wrong
    arity, an undeclared variable, a type mismatch, a duplicate declaration."""


class UnsupportedFeatureError(PddlError):
    """Valid PDDL that this library deliberately does not handle (numeric conditions and
    effects other than action costs, durative actions, PDDL+ processes)."""


class PlannerSetupError(PddlError):
    """Fast Downward cannot be started at all (the driver is missing)."""
