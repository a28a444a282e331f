"""Log records of every service, recorded with the run."""

from __future__ import annotations

import enum

from schemas.base import Message, Topic


class LogLevel(enum.IntEnum):
    # Values of Foxglove's Log schema, so a viewer can colour them.
    DEBUG = 1
    INFO = 2
    WARNING = 3
    ERROR = 4
    FATAL = 5


class LogRecord(Message, frozen=True, kw_only=True):
    service: str
    level: LogLevel
    message: str
    logger: str = ""


LOG: Topic[LogRecord, None] = Topic("log/*", LogRecord, doc="log records, one key per service")
