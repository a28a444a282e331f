"""Persistence of the knowledge base in the run's folder, so a restarted kb resumes.

Layout of `<run dir>/kb/`:
- `journal.jsonl`: one WorldDelta per line, appended and flushed to disk before the delta
  is published;
- `snapshot.json`: the WorldState at some revision, replaced atomically every
  `snapshot_every` revisions.
Resuming loads the snapshot and re-applies the journal's later deltas in order. A last
line cut short by a crash is skipped (it was never published).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import msgspec

from schemas.world import WorldDelta, WorldState

log = logging.getLogger("refplan.kb.journal")

_delta_decoder = msgspec.json.Decoder(WorldDelta)
_state_decoder = msgspec.json.Decoder(WorldState)
_encoder = msgspec.json.Encoder()


class Journal:
    def __init__(self, folder: Path, snapshot_every: int = 50) -> None:
        self.folder = folder
        self.snapshot_every = snapshot_every
        folder.mkdir(parents=True, exist_ok=True)
        self._journal_path = folder / "journal.jsonl"
        self._snapshot_path = folder / "snapshot.json"
        _drop_torn_tail(self._journal_path)
        self._file = self._journal_path.open("ab")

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
        self._file.write(_encoder.encode(delta) + b"\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def snapshot(self, state: WorldState) -> None:
        if state.revision % self.snapshot_every:
            return
        tmp = self._snapshot_path.with_suffix(".tmp")
        tmp.write_bytes(_encoder.encode(state))
        os.replace(tmp, self._snapshot_path)

    def close(self) -> None:
        self._file.close()


def _drop_torn_tail(path: Path) -> None:
    """Cut a last line without its newline (a crash mid-write) so appends start clean."""
    if not path.exists():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
        log.warning("%s: dropping %d bytes of a torn last line", path, len(data) - keep)
        with path.open("r+b") as file:
            file.truncate(keep)
