"""A run as one logical recording, in the order replay feeds it: the parts in part order
(`<run>.mcap`, `<run>.part2.mcap`, ...; any part names the run), each part in file order,
the samples a restarted recorder recorded twice dropped (`recorder.runs`' rule: the same
publisher and sequence number on the same topic).

File order, not log-time order: the recorder writes each sample as it arrives, so file order
is the order the run saw; log time is the sample's own stamp, and an exchange is stamped with
its request's time although it is mirrored after the answer (a plan takes sim time).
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
            for message in RecordingScan(part).messages():
                channel = message.channel
                if channel.source:
                    identity = (channel.topic, channel.source, message.sequence)
                    if identity in seen:
                        continue
                    seen.add(identity)
                messages.append(message)
    except RecordingReadError as error:
        raise ReplayError(str(error)) from None
    return ReplayRun(parts, run.metadata, tuple(messages))
