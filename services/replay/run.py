"""A run as one logical recording, read by the recorder's own reader (`recorder.runs`):
every part (`<run>.mcap`, `<run>.part2.mcap`, ...; any part names the run), samples recorded
twice dropped, in log-time (sim-time) order."""

from __future__ import annotations

from pathlib import Path

from services.recorder.errors import RecordingReadError
from services.recorder.runs import RecordedRun, open_run
from services.replay.errors import ReplayError

__all__ = ["RecordedRun", "read_run"]


def read_run(path: Path) -> RecordedRun:
    """The run `path` belongs to; ReplayError with one line if a part is missing or not a
    recording."""
    try:
        return open_run(path)
    except RecordingReadError as error:
        raise ReplayError(str(error)) from None
