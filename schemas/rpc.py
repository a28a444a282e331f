"""Request/reply exchanges, mirrored onto a published key so that runs record them.

Zenoh subscribers never see queries, so every queryable publishes, after answering, what
it was asked and what it answered. A recording thus holds every input of every service,
and decision replay can feed requests back in their order.
"""

from __future__ import annotations

from typing import Any

from schemas.base import Message, Topic


class Exchange(Message, frozen=True, kw_only=True):
    """One answered request. `request` is the request as sent when it was JSON (else
    `null`, and `request_bytes` holds it verbatim: garbage is recorded too)."""

    service: str
    key: str
    ok: bool
    request: Any = None
    request_bytes: bytes = b""
    reply: Any = None


RPC_EXCHANGE: Topic[Exchange, None] = Topic(
    "rpc/*", Exchange, doc="each service's answered requests, with replies"
)
