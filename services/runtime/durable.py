"""Files that survive a crash: journals of one record per line and whole-file snapshots.

Rules:
- An appended line is flushed and fsync'ed before `append_line` returns, so a record the
  caller acted on is on disk.
- A crash can tear only the last line (no newline yet); `drop_torn_tail` cuts it before
  appending again, so a half-written record never merges with the next one.
- A snapshot is written to a temporary file, fsync'ed, then renamed over the old one by
  the caller (`write_durably` does the first two).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import BinaryIO

log = logging.getLogger("refplan.durable")


def append_line(file: BinaryIO, record: bytes) -> None:
    """Append `record` and a newline to the open journal `file`, durably (an unbuffered
    file may take a write in parts); an OSError leaves the caller to cut the file back."""
    line = memoryview(record + b"\n")
    written = 0
    while written < len(line):
        written += file.write(line[written:]) or 0
    file.flush()
    os.fsync(file.fileno())


def write_durably(path: Path, data: bytes) -> None:
    with path.open("wb") as file:
        file.write(data)
        file.flush()
        os.fsync(file.fileno())


def drop_torn_tail(path: Path) -> None:
    """Cut a last line without its newline (a crash mid-write) so appends start clean."""
    if not path.exists():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
        log.warning("%s: dropping %d bytes of a torn last line", path, len(data) - keep)
        with path.open("r+b") as file:
            file.truncate(keep)
