"""A run as one logical recording, in the order replay feeds it: the parts in part order
(`<run>.mcap`, `<run>.part2.mcap`, ...; any part names the run), each part in file order,
the samples a restarted recorder recorded twice dropped (`recorder.runs`' rule: the same
publisher and sequence number on the same topic).

File order, not log-time order: the recorder writes each sample as it arrives, so file order
is the order the run saw; log time is the sample's own stamp, and an exchange is stamped with
its request's time although it is mirrored after the answer (a plan takes sim time).

Except for the samples a restarted recorder fetched from the publishers' caches: they come
publisher by publisher, after newer samples of others. A sample that carries its publisher's
Zenoh timestamp (the writer's `publish_time`, a hybrid logical clock) and is older than one
written before it in its part is placed back among them by that timestamp, behind the last
older one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from services.recorder.errors import RecordingReadError
from services.recorder.recovery import RecordedMessage, RecordingScan
from services.recorder.runs import open_run
from services.replay.errors import ReplayError


@dataclass(frozen=True)
class ReplayRun:
    parts: tuple[Path, ...]
    metadata: dict[str, dict[str, str]]  # each record as the earliest part holding it has it
    messages: tuple[RecordedMessage, ...]  # in replay order


def read_run(path: Path) -> ReplayRun:
    """The run `path` belongs to; ReplayError with one line if a part is missing or not a
    recording."""
    try:
        run = open_run(path)
        parts = tuple(part.path for part in run.parts)
        seen: set[tuple[str, str, int]] = set()
        messages: list[RecordedMessage] = []
        for part in parts:
            kept: list[RecordedMessage] = []
            for message in RecordingScan(part).messages():
                channel = message.channel
                if channel.source:
                    identity = (channel.topic, channel.source, message.sequence)
                    if identity in seen:
                        continue
                    seen.add(identity)
                kept.append(message)
            messages.extend(in_publication_order(kept))
    except RecordingReadError as error:
        raise ReplayError(str(error)) from None
    return ReplayRun(parts, run.metadata, tuple(messages))


def published_ns(message: RecordedMessage) -> int | None:
    """The publisher's timestamp of `message`, if the recording has it (the writer sets
    `publish_time` to the log time when the sample carried none)."""
    if message.publish_time_ns == message.log_time_ns:
        return None
    return message.publish_time_ns


def in_publication_order(part: list[RecordedMessage]) -> list[RecordedMessage]:
    """`part` in file order, but each timestamped sample older than a timestamped one
    written before it moved back behind the last one older than itself (samples without
    a timestamp stay where they are)."""
    placed: list[RecordedMessage] = []
    newest = 0
    for message in part:
        stamp = published_ns(message)
        if stamp is None or stamp >= newest:
            placed.append(message)
            newest = newest if stamp is None else stamp
            continue
        index = len(placed)
        while index > 0:
            before = published_ns(placed[index - 1])
            if before is not None and before <= stamp:
                break
            index -= 1
        placed.insert(index, message)
    return placed
