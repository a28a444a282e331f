"""The recorder's one exception root."""

from __future__ import annotations

from pathlib import Path


class RecorderError(Exception):
    """Something the recorder cannot do; the message names the file and the reason."""


class RecordingReadError(RecorderError):
    """A file that cannot be read as a recording (missing, unreadable, not MCAP)."""

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason
