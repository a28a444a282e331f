"""Matching of Zenoh key expressions, for the in-memory bus and the recorder's table.

`*` matches exactly one chunk, `**` any number of chunks (zero included). Only the
subset the project uses: no `$*` partial-chunk wildcards.
"""

from __future__ import annotations

import functools


def matches(pattern: str, key: str) -> bool:
    """Whether concrete `key` is matched by key expression `pattern`."""
    return _match(tuple(pattern.split("/")), tuple(key.split("/")))


@functools.cache
def _match(pattern: tuple[str, ...], key: tuple[str, ...]) -> bool:
    if not pattern:
        return not key
    head, rest = pattern[0], pattern[1:]
    if head == "**":
        return any(_match(rest, key[i:]) for i in range(len(key) + 1))
    return bool(key) and head in ("*", key[0]) and _match(rest, key[1:])
