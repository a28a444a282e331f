"""The exception root of ``services.bench``."""

from __future__ import annotations


class BenchError(Exception):
    """A benchmark could not produce its figure; the message says which and why."""
