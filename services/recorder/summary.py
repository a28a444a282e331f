"""What a recording holds, at a glance: channels, counts, sim-time range, metadata.

A finished recording is summarised from its MCAP summary section (statistics and channel
records, no message is decompressed). One without a usable summary is read by
`recovery.RecordingScan`, and the summary says so and where reading stopped.

`summarize_run` summarises a run recorded in several part files as one recording
(`runs.open_run`: parts joined, duplicates dropped) and lists the parts. Channels are
listed per topic, encoding and schema (a topic whose publisher restarted has one MCAP
channel per publisher; they are counted together).
"""

from __future__ import annotations

import collections
from pathlib import Path

import msgspec
from mcap.reader import SeekingReader

from services.recorder.parts import run_parts
from services.recorder.recovery import (
    TORN_RECORD_ERRORS,
    Completeness,
    RecordingScan,
    check_mcap,
    has_footer,
)
from services.recorder.runs import open_run


class ChannelSummary(msgspec.Struct, frozen=True, kw_only=True):
    id: int
    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    message_count: int


class PartSummary(msgspec.Struct, frozen=True, kw_only=True):
    path: str
    size_bytes: int
    completeness: Completeness
    valid_bytes: int
    stop_reason: str
    message_count: int
    duplicates: int  # messages an earlier part holds already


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
    parts: list[PartSummary] = msgspec.field(default_factory=list)  # empty: one file
    duplicates: int = 0  # messages recorded in two parts, counted once


def summarize_run(path: Path) -> RecordingSummary:
    """Summarise the run `path` belongs to: all its part files as one recording (just
    `summarize(path)` when the run has one file)."""
    check_mcap(path)
    paths = run_parts(path)
    if len(paths) <= 1:
        return summarize(path)
    run = open_run(path)
    counts: collections.Counter[tuple[str, str, str, str]] = collections.Counter()
    first_ids: dict[tuple[str, str, str, str], int] = {}
    for message in run.messages:
        c = message.channel
        group = (c.topic, c.message_encoding, c.schema_name, c.schema_encoding)
        counts[group] += 1
        first_ids.setdefault(group, len(first_ids) + 1)
    channels = [
        ChannelSummary(
            id=first_ids[group],
            topic=group[0],
            message_encoding=group[1],
            schema_name=group[2],
            schema_encoding=group[3],
            message_count=count,
        )
        for group, count in counts.items()
    ]
    times = [m.log_time_ns for m in run.messages]
    parts = [
        PartSummary(
            path=str(p.path),
            size_bytes=p.size_bytes,
            completeness=p.completeness,
            valid_bytes=p.valid_bytes,
            stop_reason=p.stop_reason,
            message_count=p.message_count,
            duplicates=p.duplicates,
        )
        for p in run.parts
    ]
    return RecordingSummary(
        path=str(run.path),
        size_bytes=sum(p.size_bytes for p in parts),
        completeness=run.completeness,
        message_count=len(run.messages),
        first_log_time_ns=min(times) if times else None,
        last_log_time_ns=max(times) if times else None,
        channels=sorted(channels, key=lambda c: c.id),
        metadata=run.metadata,
        valid_bytes=sum(p.valid_bytes for p in parts),
        stop_reason="; ".join(f"{p.path}: {p.stop_reason}" for p in parts if p.stop_reason),
        parts=parts,
        duplicates=run.duplicates,
    )


def _merged(channels: list[ChannelSummary]) -> list[ChannelSummary]:
    """One entry per topic, encoding and schema (the first channel's id), counts summed."""
    merged: dict[tuple[str, str, str, str], ChannelSummary] = {}
    for c in sorted(channels, key=lambda c: c.id):
        group = (c.topic, c.message_encoding, c.schema_name, c.schema_encoding)
        known = merged.get(group)
        count = c.message_count + (known.message_count if known else 0)
        merged[group] = msgspec.structs.replace(known or c, message_count=count)
    return list(merged.values())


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
        channels=_merged(channels),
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
    channels = _merged(channels)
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
