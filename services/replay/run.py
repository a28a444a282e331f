"""A run as one logical recording: `<run>.mcap`, then `<run>.part2.mcap`, `<run>.part3.mcap`
... (a restarted recorder continues its run in a new part).

Order rule: the parts in part order; inside a part, messages by log time (sim time), ties in
file order. A part starts its stamps afresh (unstamped messages before its first stamp get
0), so parts are never merged by time.
"""

from __future__ import annotations

import glob
import re
from dataclasses import dataclass
from pathlib import Path

from services.recorder.errors import RecordingReadError
from services.recorder.provenance import RUN_METADATA
from services.recorder.recovery import RecordedMessage, RecordingScan
from services.replay.errors import ReplayError

_PART = re.compile(r"^(?P<run>.+)\.part(?P<number>[0-9]+)\.mcap$")
SUFFIX = ".mcap"


@dataclass(frozen=True)
class RecordedRun:
    parts: tuple[Path, ...]
    metadata: dict[str, dict[str, str]]  # of the first part that has any
    messages: tuple[RecordedMessage, ...]  # in replay order


def run_parts(path: Path) -> tuple[Path, ...]:
    """Every part of the run `path` belongs to (`path` may name any part), in order."""
    match = _PART.match(path.name)
    base = path.with_name(match["run"] + SUFFIX) if match else path
    if not path.exists():
        raise ReplayError(f"{path}: no such file")
    numbered: list[tuple[int, Path]] = []
    for candidate in path.parent.glob(f"{glob.escape(base.stem)}.part*{SUFFIX}"):
        part = _PART.match(candidate.name)
        if part and part["run"] == base.stem:
            numbered.append((int(part["number"]), candidate))
    first = (base,) if base.exists() else ()
    return first + tuple(p for _, p in sorted(numbered))


def read_run(path: Path) -> RecordedRun:
    """Read the run `path` belongs to, every part, in replay order. Raises ReplayError with
    one line for a file that is missing or not a recording."""
    parts = run_parts(path)
    metadata: dict[str, dict[str, str]] = {}
    messages: list[RecordedMessage] = []
    for part in parts:
        try:
            scan = RecordingScan(part)
            read = list(enumerate(scan.messages()))
        except RecordingReadError as error:
            raise ReplayError(str(error)) from None
        read.sort(key=lambda item: (item[1].log_time_ns, item[0]))
        messages += [message for _, message in read]
        if not metadata:
            metadata = scan.metadata
        elif _run_id(scan.metadata) not in ("", _run_id(metadata)):
            raise ReplayError(
                f"{part}: a part of run {_run_id(scan.metadata)!r}, not of "
                f"{_run_id(metadata)!r} like {parts[0].name}"
            )
    return RecordedRun(parts, metadata, tuple(messages))


def _run_id(metadata: dict[str, dict[str, str]]) -> str:
    return metadata.get(RUN_METADATA, {}).get("run_id", "")
