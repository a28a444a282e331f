"""What `refplan up` says while it runs: one line per event, to the terminal and to the
run's log file, never fatal.

Rule: a supervisor whose stdout or stderr is closed (`refplan up | head -3`) or whose
log disk is full keeps the stack running. A failed write disables that one destination
(and says so on the other, if it still works); it never raises into the supervisor.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import TextIO

PREFIX = "[refplan up]"


class Console:
    """Writes each line to `stream` (the terminal) and appends it to `log_path`."""

    def __init__(self, stream: TextIO, log_path: Path | None = None) -> None:
        self._stream: TextIO | None = stream
        self._log: TextIO | None = None
        self.failures: list[str] = []
        self.log_path = log_path
        if log_path is not None:
            self.open_log(log_path)

    def open_log(self, log_path: Path) -> None:
        """Append later lines to `log_path` too (the run's folder is known only once the
        run has an id)."""
        self.log_path = log_path
        try:
            self._log = log_path.open("a", buffering=1)
        except OSError as error:
            self._fail("log", f"cannot open {log_path}: {error.strerror}")

    def say(self, line: str) -> None:
        text = f"{PREFIX} {line}\n"
        if self._stream is not None:
            try:
                self._stream.write(text)
                self._stream.flush()
            except (OSError, ValueError) as error:  # ValueError: the stream was closed
                self._stream = None
                self._fail("terminal", f"{error}")
        if self._log is not None:
            try:
                self._log.write(text)
                self._log.flush()
            except (OSError, ValueError) as error:
                self._log = None
                self._fail("log", f"cannot write {self.log_path}: {error}")

    def _fail(self, which: str, reason: str) -> None:
        self.failures.append(f"{which}: {reason}")
        notice = f"{PREFIX} {which} output stopped ({reason}); the stack keeps running\n"
        for stream in (self._stream, self._log):
            if stream is not None:
                with contextlib.suppress(OSError, ValueError):
                    stream.write(notice)
                    stream.flush()

    def close(self) -> None:
        if self._log is not None:
            with contextlib.suppress(OSError, ValueError):
                self._log.close()
            self._log = None
