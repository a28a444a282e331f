"""The exception root of ``services.scenarios``."""

from __future__ import annotations


class ScenarioError(Exception):
    """Any failure to build, read or write a scenario."""


class WorldError(ScenarioError):
    """An inconsistent world description (a name declared twice, a missing value)."""


class GeneratorError(ScenarioError):
    """A generator called with an unusable argument; the message quotes the value."""


class CatalogueError(ScenarioError):
    """A malformed ``scenarios.toml``; the message names the file, the entry and the key."""
