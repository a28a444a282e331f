"""Recordings made from a recording: split into parts, with messages added or metadata
replaced, written by the recorder's own writer (which stamps each payload as the recorder
does)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path

from services.recorder.recovery import RecordingScan
from services.recorder.writer import RunWriter

Message = tuple[str, bytes]  # key, payload


def messages_of(path: Path) -> tuple[list[Message], dict[str, dict[str, str]]]:
    """The messages of `path` in file order, and its metadata."""
    scan = RecordingScan(path)
    messages = [(m.channel.topic, m.data) for m in scan.messages()]
    return messages, scan.metadata


def write_recording(
    path: Path, messages: Sequence[Message], metadata: Mapping[str, Mapping[str, str]]
) -> Path:
    with RunWriter.create(path, metadata=metadata) as writer:
        for key, payload in messages:
            writer.write(key, payload)
    return path


def split_run(source: Path, folder: Path, run: str, at: Sequence[int]) -> list[Path]:
    """`source` cut before each message index of `at`: `<run>.mcap`, `<run>.part2.mcap`, ...
    each with the metadata of `source`, as a restarted recorder writes them."""
    messages, metadata = messages_of(source)
    bounds = [0, *at, len(messages)]
    parts = []
    for number, (start, end) in enumerate(itertools.pairwise(bounds), 1):
        name = f"{run}.mcap" if number == 1 else f"{run}.part{number}.mcap"
        parts.append(write_recording(folder / name, messages[start:end], metadata))
    return parts
