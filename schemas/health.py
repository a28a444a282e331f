"""Liveliness: one token per ready service; it vanishes when the process dies."""

from __future__ import annotations

from schemas.base import Kind, Message, Topic


class Health(Message, frozen=True, kw_only=True):
    """The token's key names the service; tokens carry no payload. Listed for the table."""

    service: str


HEALTH: Topic[Health, None] = Topic(
    "health/*", Health, kind=Kind.LIVELINESS, doc="liveliness token of each ready service"
)
