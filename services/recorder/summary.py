"""What a recording holds, at a glance: channels, counts, sim-time range, metadata.

A finished recording is summarised from its MCAP summary section (statistics and channel
records, no message is decompressed). One without a usable summary is read by
`recovery.RecordingScan`, and the summary says so and where reading stopped.
"""

from __future__ import annotations

import collections
from pathlib import Path

import msgspec
from mcap.reader import SeekingReader

from services.recorder.recovery import (
    TORN_RECORD_ERRORS,
    Completeness,
    RecordingScan,
    check_mcap,
    has_footer,
)


class ChannelSummary(msgspec.Struct, frozen=True, kw_only=True):
    id: int
    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    message_count: int


class RecordingSummary(msgspec.Struct, frozen=True, kw_only=True):
    """Times are the messages' `log_time`, i.e. sim time in integer nanoseconds."""

    path: str
    size_bytes: int
    completeness: Completeness
    message_count: int
    first_log_time_ns: int | None  # None: no messages
    last_log_time_ns: int | None
    channels: list[ChannelSummary]
    metadata: dict[str, dict[str, str]]
    valid_bytes: int  # bytes read; equals size_bytes for a finished recording
    stop_reason: str = ""  # why a recovered read stopped


def summarize(path: Path) -> RecordingSummary:
    """Summarise the recording at `path`; raises RecordingReadError if it is not one."""
    size_bytes = check_mcap(path)
    if has_footer(path):
        summary = _from_summary_section(path, size_bytes)
        if summary is not None:
            return summary
    return _from_scan(path)


def _from_summary_section(path: Path, size_bytes: int) -> RecordingSummary | None:
    with path.open("rb") as stream:
        reader = SeekingReader(stream)
        try:
            summary = reader.get_summary()
            metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}
        except TORN_RECORD_ERRORS:
            return None
    if summary is None or summary.statistics is None:
        return None
    statistics = summary.statistics
    channels = []
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        channels.append(
            ChannelSummary(
                id=channel.id,
                topic=channel.topic,
                message_encoding=channel.message_encoding,
                schema_name=schema.name if schema else "",
                schema_encoding=schema.encoding if schema else "",
                message_count=statistics.channel_message_counts.get(channel.id, 0),
            )
        )
    empty = statistics.message_count == 0
    return RecordingSummary(
        path=str(path),
        size_bytes=size_bytes,
        completeness=Completeness.FINISHED,
        message_count=statistics.message_count,
        first_log_time_ns=None if empty else statistics.message_start_time,
        last_log_time_ns=None if empty else statistics.message_end_time,
        channels=sorted(channels, key=lambda c: c.id),
        metadata=metadata,
        valid_bytes=size_bytes,
    )


def _from_scan(path: Path) -> RecordingSummary:
    scan = RecordingScan(path)
    counts: collections.Counter[int] = collections.Counter()
    first_ns: int | None = None
    last_ns: int | None = None
    for message in scan.messages():
        counts[message.channel.id] += 1
        t = message.log_time_ns
        first_ns = t if first_ns is None else min(first_ns, t)
        last_ns = t if last_ns is None else max(last_ns, t)
    channels = [
        ChannelSummary(
            id=c.id,
            topic=c.topic,
            message_encoding=c.message_encoding,
            schema_name=c.schema_name,
            schema_encoding=c.schema_encoding,
            message_count=counts[c.id],
        )
        for c in sorted(scan.channels.values(), key=lambda c: c.id)
    ]
    return RecordingSummary(
        path=str(path),
        size_bytes=scan.size_bytes,
        completeness=scan.completeness,
        message_count=sum(counts.values()),
        first_log_time_ns=first_ns,
        last_log_time_ns=last_ns,
        channels=channels,
        metadata=scan.metadata,
        valid_bytes=scan.valid_bytes,
        stop_reason=scan.stop_reason,
    )
