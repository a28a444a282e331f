"""Persistence of the knowledge base in the run's folder, so a restarted kb resumes.

Layout of `<run dir>/kb/`:
- `journal.jsonl`: one WorldDelta per line, written to disk (fsync) *before* the kb's state
  changes in memory and before the delta is published (write-ahead);
- `snapshot.json`: the WorldState at some revision, replaced atomically every
  `snapshot_every` revisions;
- `running.json`: the skill running now and the effects it is expected to make, so that a
  restarted kb still judges them expected; removed when the skill ends.
Resuming loads the snapshot and re-applies the journal's later deltas in order. A last
line cut short by a crash is skipped (it was never published).

A failed append (disk full, ...) raises `JournalWriteError` and cuts the file back to its
last complete line, so the bytes of the failed line can never merge with a later one; the
caller then refuses the change. A failed snapshot or running-skill write is only logged:
the journal alone restores the state.
"""

from __future__ import annotations

import contextlib
import logging
import os
from pathlib import Path

import msgspec

from schemas.world import Fact, WorldDelta, WorldState
from services.kb.errors import JournalWriteError
from services.runtime.durable import append_line, drop_torn_tail, write_durably

log = logging.getLogger("refplan.kb.journal")

_delta_decoder = msgspec.json.Decoder(WorldDelta)
_state_decoder = msgspec.json.Decoder(WorldState)
_encoder = msgspec.json.Encoder()


class RunningSkillRecord(msgspec.Struct, frozen=True, kw_only=True):
    """The running skill as `running.json` keeps it (a file of the kb's, not a wire type)."""

    skill_id: str
    adds: tuple[Fact, ...] = ()
    deletes: tuple[Fact, ...] = ()


_running_decoder = msgspec.json.Decoder(RunningSkillRecord)


class Journal:
    def __init__(self, folder: Path, snapshot_every: int = 50) -> None:
        self.folder = folder
        self.snapshot_every = snapshot_every
        folder.mkdir(parents=True, exist_ok=True)
        self._journal_path = folder / "journal.jsonl"
        self._snapshot_path = folder / "snapshot.json"
        self._running_path = folder / "running.json"
        drop_torn_tail(self._journal_path)
        # Unbuffered: a failed write leaves no bytes in a Python buffer for a later flush.
        self._file = self._journal_path.open("ab", buffering=0)
        self._good_size = self._journal_path.stat().st_size

    def load(self) -> tuple[WorldState | None, list[WorldDelta]]:
        """The latest snapshot (or None) and the journaled deltas after it, in order."""
        snapshot = None
        if self._snapshot_path.exists():
            snapshot = _state_decoder.decode(self._snapshot_path.read_bytes())
        after = snapshot.revision if snapshot else 0
        deltas: list[WorldDelta] = []
        if self._journal_path.exists():
            for number, line in enumerate(self._journal_path.read_bytes().splitlines(), 1):
                try:
                    delta = _delta_decoder.decode(line)
                except msgspec.DecodeError:
                    log.warning("%s:%d: skipping an undecodable line", self._journal_path, number)
                    continue
                if delta.revision > after:
                    deltas.append(delta)
        return snapshot, deltas

    def append(self, delta: WorldDelta) -> None:
        """Write `delta` durably, or raise JournalWriteError with the file as it was."""
        record = _encoder.encode(delta)
        try:
            append_line(self._file, record)
        except OSError as error:
            self._cut_back()
            raise JournalWriteError(
                f"{self._journal_path}: cannot journal revision {delta.revision}: "
                f"{error.strerror or error}; the change was not made"
            ) from None
        self._good_size += len(record) + 1

    def _cut_back(self) -> None:
        try:
            os.ftruncate(self._file.fileno(), self._good_size)
        except OSError as error:  # the next load drops a torn last line all the same
            log.error("%s: cannot cut back a failed append: %s", self._journal_path, error)

    def snapshot(self, state: WorldState) -> None:
        if state.revision % self.snapshot_every:
            return
        tmp = self._snapshot_path.with_suffix(".tmp")
        try:
            write_durably(tmp, _encoder.encode(state))
            os.replace(tmp, self._snapshot_path)
        except OSError as error:
            with contextlib.suppress(OSError):
                tmp.unlink()
            log.warning(
                "%s: no snapshot at revision %d (%s); the journal still holds every delta",
                self._snapshot_path,
                state.revision,
                error.strerror or error,
            )

    def save_running(self, record: RunningSkillRecord | None) -> None:
        """Keep the running skill's expected effects (None: no skill runs)."""
        try:
            if record is None:
                self._running_path.unlink(missing_ok=True)
                return
            tmp = self._running_path.with_suffix(".tmp")
            write_durably(tmp, _encoder.encode(record))
            os.replace(tmp, self._running_path)
        except OSError as error:
            log.warning(
                "%s: cannot keep the running skill (%s): after a restart its effects "
                "would look unexpected",
                self._running_path,
                error.strerror or error,
            )

    def load_running(self) -> RunningSkillRecord | None:
        if not self._running_path.exists():
            return None
        try:
            return _running_decoder.decode(self._running_path.read_bytes())
        except msgspec.DecodeError as error:
            log.warning("%s: ignoring an undecodable running skill: %s", self._running_path, error)
            return None

    def close(self) -> None:
        self._file.close()
