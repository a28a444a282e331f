"""`refplan inspect`: what a recording holds: channels, counts, sim-time range, metadata.

A recording that was not finished (the recorder was killed) has no summary; it is read by
recovery up to its last complete chunk, and the output says so. A run recorded in several
part files (`<run>.mcap`, `<run>.part2.mcap`, ...) is shown as one recording, given any of
its parts, with a line per part.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import msgspec

from services.recorder.errors import RecordingReadError
from services.recorder.recovery import Completeness
from services.recorder.summary import RecordingSummary, summarize_run

NAME = "inspect"
HELP = "Show the channels, message counts, sim-time range and metadata of a recording."

NS_PER_S = 1_000_000_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "example: refplan inspect recordings/20260101T120000Z_foundation.mcap"
    parser.add_argument("file", type=Path, metavar="FILE", help="an MCAP recording")
    parser.add_argument(
        "--json", action="store_true", help="print the summary as JSON (times in ns)"
    )


def run(args: argparse.Namespace) -> int:
    try:
        summary = summarize_run(args.file)
    except RecordingReadError as error:
        print(f"refplan inspect: {error}", file=sys.stderr)
        return 2
    if args.json:
        sys.stdout.write(msgspec.json.format(msgspec.json.encode(summary), indent=2).decode())
        sys.stdout.write("\n")
    else:
        sys.stdout.write(format_summary(summary))
    return 0


def format_seconds(stamp_ns: int) -> str:
    """Integer nanoseconds as exact decimal seconds (`12.500000000`)."""
    return f"{stamp_ns // NS_PER_S}.{stamp_ns % NS_PER_S:09d}"


def format_summary(summary: RecordingSummary) -> str:
    lines = [f"{summary.path}  ({summary.size_bytes} bytes)"]
    if summary.parts:
        lines.append(
            f"parts:     {len(summary.parts)} files joined as one recording, "
            f"{summary.duplicates} messages recorded twice counted once"
        )
        for part in summary.parts:
            state = part.completeness.value
            if part.stop_reason:
                state += f" ({part.stop_reason})"
            lines.append(
                f"  {part.path}: {part.message_count} messages "
                f"({part.duplicates} duplicates), {state}"
            )
    if summary.completeness is Completeness.FINISHED:
        lines.append("state:     finished (summary and index present)")
    else:
        lines.append(
            "state:     NOT FINISHED (no summary): read by recovery up to byte "
            f"{summary.valid_bytes} of {summary.size_bytes}; {summary.stop_reason}"
        )
    if summary.first_log_time_ns is None or summary.last_log_time_ns is None:
        lines.append("sim time:  no messages")
    else:
        first, last = summary.first_log_time_ns, summary.last_log_time_ns
        lines.append(
            f"sim time:  {format_seconds(first)} s .. {format_seconds(last)} s "
            f"(log_time {first} .. {last} ns)"
        )
    channels = len(summary.channels)
    plural = "" if channels == 1 else "s"
    lines.append(f"messages:  {summary.message_count} on {channels} channel{plural}")
    if summary.channels:
        rows = [("count", "encoding", "schema", "topic")]
        rows += [
            (
                str(c.message_count),
                c.message_encoding,
                f"{c.schema_name} ({c.schema_encoding})" if c.schema_name else "-",
                c.topic,
            )
            for c in summary.channels
        ]
        widths = [max(len(row[i]) for row in rows) for i in range(3)]
        for count, encoding, schema, topic in rows:
            lines.append(
                f"  {count:>{widths[0]}}  {encoding:<{widths[1]}}  {schema:<{widths[2]}}  {topic}"
            )
    for name, record in summary.metadata.items():
        lines.append(f"metadata {name}:")
        lines.extend(f"  {key}: {value}" for key, value in record.items())
    return "\n".join(lines) + "\n"
