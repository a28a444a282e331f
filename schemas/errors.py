"""Typed error replies: a request never fails silently."""

from __future__ import annotations

import enum

from schemas.base import Message


class ErrorCode(enum.Enum):
    MALFORMED = "malformed"  # the payload did not decode as the expected type
    INVALID = "invalid"  # decoded, but violates the receiver's rules (unknown object, ...)
    NOT_FOUND = "not_found"
    CONFLICT = "conflict"  # e.g. a stale revision, a busy executor
    UNAVAILABLE = "unavailable"  # the service cannot answer now
    TIMEOUT = "timeout"  # no reply within the caller's deadline
    INTERNAL = "internal"  # a bug in the replying service; its log has the trace


class ErrorReply(Message, frozen=True, kw_only=True):
    """The reply to a request that could not be served. `detail` says what, where, the value."""

    code: ErrorCode
    detail: str
    service: str = ""
    key: str = ""
