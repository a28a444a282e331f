"""The replay tool's one exception root."""

from __future__ import annotations


class ReplayError(Exception):
    """A recording that cannot be replayed: the message names the file and what is missing
    or wrong."""
