"""A run's part files read back as one logical recording.

A run recorded in parts (`parts`: the recorder restarted, or gave a part up on a full
disk) is one stream: `open_run(path)`, for any part's path, reads every part of the run in
part order, drops the samples recorded twice (a restarted recorder fetches the publishers'
recent history, some of which the previous part already holds: the same publisher and
sequence number on the same topic), and orders the rest by log time (sim time), ties in
part and file order. Samples of unknown origin are never taken for duplicates.

Each part is read as `recovery.RecordingScan` reads a file: a part cut short by a crash
yields its complete chunks, and says where it stopped.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from services.recorder.errors import RecordingReadError
from services.recorder.parts import run_parts
from services.recorder.recovery import Completeness, RecordedMessage, RecordingScan, check_mcap


@dataclass(frozen=True, slots=True)
class PartInfo:
    path: Path
    size_bytes: int
    completeness: Completeness
    valid_bytes: int  # bytes read; the rest was torn or missing
    stop_reason: str  # why a recovered read stopped ("" when finished)
    message_count: int  # messages read from this part
    duplicates: int  # of those, already recorded by an earlier part


@dataclass(frozen=True)
class RecordedRun:
    """One run: its messages (de-duplicated, in log-time order), its metadata (each record
    as the earliest part holding it has it), and what each part contributed."""

    path: Path  # the run's first existing part
    messages: tuple[RecordedMessage, ...]
    metadata: dict[str, dict[str, str]]
    parts: tuple[PartInfo, ...]

    @property
    def duplicates(self) -> int:
        return sum(part.duplicates for part in self.parts)

    @property
    def completeness(self) -> Completeness:
        finished = all(p.completeness is Completeness.FINISHED for p in self.parts)
        return Completeness.FINISHED if finished else Completeness.RECOVERED

    def __iter__(self) -> Iterator[RecordedMessage]:
        return iter(self.messages)


def open_run(path: Path) -> RecordedRun:
    """Every part of `path`'s run as one recording; raises RecordingReadError if `path`
    (or any part) is not a recording."""
    check_mcap(path)
    paths = run_parts(path) or [path]
    seen: set[tuple[str, str, int]] = set()
    metadata: dict[str, dict[str, str]] = {}
    parts: list[PartInfo] = []
    kept: list[tuple[int, int, int, RecordedMessage]] = []
    for index, part in enumerate(paths):
        scan = RecordingScan(part)
        read = duplicates = 0
        for position, message in enumerate(scan.messages()):
            read += 1
            channel = message.channel
            if channel.source:
                identity = (channel.topic, channel.source, message.sequence)
                if identity in seen:
                    duplicates += 1
                    continue
                seen.add(identity)
            kept.append((message.log_time_ns, index, position, message))
        for name, record in scan.metadata.items():
            metadata.setdefault(name, record)
        parts.append(
            PartInfo(
                path=part,
                size_bytes=scan.size_bytes,
                completeness=scan.completeness,
                valid_bytes=scan.valid_bytes,
                stop_reason=scan.stop_reason,
                message_count=read,
                duplicates=duplicates,
            )
        )
    kept.sort(key=lambda entry: entry[:3])
    return RecordedRun(
        path=paths[0],
        messages=tuple(entry[3] for entry in kept),
        metadata=metadata,
        parts=tuple(parts),
    )


__all__ = ["PartInfo", "RecordedRun", "RecordingReadError", "open_run"]
