"""Base classes of the wire contract and the key-expression table entry.

Rules every wire type follows:
- frozen, keyword-only msgspec Structs; alternatives are tagged unions (`tag` = class name);
- every field added after a type is first published has a default, so old messages still
  decode with a new reader, and unknown fields are ignored, so new messages decode with an
  old reader;
- times are integer nanoseconds of *sim* time (`stamp_ns`), never the wall clock.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, TypeVar

import msgspec

DEFAULT_NAMESPACE = "default"
KEY_ROOT = "refplan"


class Message(msgspec.Struct, frozen=True, kw_only=True, omit_defaults=False):
    """A message on the bus. `stamp_ns` is the sim time it refers to."""

    stamp_ns: int = 0


class Kind(enum.Enum):
    """How a key expression is used on the bus."""

    PUB = "pub"
    QUERYABLE = "queryable"
    LIVELINESS = "liveliness"


MessageT = TypeVar("MessageT")
ReplyT = TypeVar("ReplyT")


class Topic(msgspec.Struct, Generic[MessageT, ReplyT], frozen=True):
    """One entry of the key-expression table: where a message type travels.

    The type parameters are what the bus's typed calls check against (`MessageT` what is
    published or requested, `ReplyT` a queryable's success reply, `None` for the rest):
    declare each entry as `NAME: Topic[Request, Reply] = Topic(...)`.

    `path` is relative to `refplan/<namespace>/`; it may contain `*` chunk wildcards that
    callers fill with `key(..., **parts)` (e.g. `sim/camera/*/image`, `camera=front`).
    For a queryable, `type` is the request type and `reply` the success reply type.
    """

    path: str
    type: Any
    kind: Kind = Kind.PUB
    reply: Any = None
    doc: str = ""

    def key(self, namespace: str = DEFAULT_NAMESPACE, *fill: str) -> str:
        """The full key expression, with each `*` chunk replaced by the next `fill`."""
        chunks = self.path.split("/")
        stars = chunks.count("*")
        if len(fill) > stars:
            raise ValueError(f"topic {self.path!r} has {stars} wildcard(s), got {len(fill)} values")
        values = iter(fill)
        filled = [next(values, "*") if c == "*" else c for c in chunks]
        return "/".join([KEY_ROOT, namespace, *filled])

    def pattern(self, namespace: str = DEFAULT_NAMESPACE) -> str:
        """The key expression matching every key of this topic."""
        return self.key(namespace)
