"""The recorder's own state: recording, or dropping messages and why."""

from __future__ import annotations

import enum

from schemas.base import Kind, Message, Topic


class RecordingState(enum.Enum):
    RECORDING = "recording"  # every message goes to `path`
    DROPPING = "dropping"  # messages are being lost (disk full, ...): see `reason`


class RecorderStatusQuery(Message, frozen=True, kw_only=True):
    pass


class RecorderStatus(Message, frozen=True, kw_only=True):
    """Published at every change of `state`, and the reply to a status query.
    `stamp_ns` is the sim time of the last message recorded."""

    state: RecordingState
    path: str  # the part file written now, or the last one written
    recorded: int = 0  # messages written by this recorder process
    dropped: int = 0  # messages lost by this recorder process
    reason: str = ""  # why messages are being dropped


RECORDER_STATUS: Topic[RecorderStatus, None] = Topic(
    "recorder/status",
    RecorderStatus,
    doc="the recorder's state at each change: recording, or dropping messages and why",
)
RECORDER_STATUS_QUERY: Topic[RecorderStatusQuery, RecorderStatus] = Topic(
    "recorder/status/query",
    RecorderStatusQuery,
    kind=Kind.QUERYABLE,
    reply=RecorderStatus,
    doc="the recorder's state now",
)
