"""The bus adapter: every sample under `refplan/<namespace>/` goes to the run's part file.

Rules:
- The file exists, with its metadata, before the subscription; the service declares
  itself ready only once the subscription exists, so whatever the supervisor starts after
  it is recorded from its first message. (Liveliness tokens are not samples: `health/*`
  is not recorded.)
- Samples come with the publishers' history (`capture`): a restarted recorder gets the
  samples published while no recorder ran, and the origin of each, so the part files read
  back as one stream without duplicates (`runs.open_run`).
- Writes, timed flushes and the final `finish()` all run on the bus's dispatcher thread,
  in order, so the writer is never used from two threads and every sample delivered
  before the stop is in the file.
- A full disk never stops the recorder: a write that fails gives the part file up (what
  reached the disk stays readable), the recorder says that it drops messages and why (log
  and `recorder/status`), and at every flush period tries a new part file; once one can be
  started it records again. No empty part file is left behind by a failed start.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from schemas.base import KEY_ROOT
from schemas.recorder import (
    RECORDER_STATUS,
    RECORDER_STATUS_QUERY,
    RecorderStatus,
    RecorderStatusQuery,
    RecordingState,
)
from services.recorder.capture import Origin, capture
from services.recorder.errors import RecorderError
from services.recorder.parts import next_part
from services.recorder.writer import DEFAULT_CHUNK_SIZE_BYTES, RunWriter
from services.runtime.bus import Bus
from services.runtime.lifecycle import EXIT_GRACE_S, ServiceContext

SERVICE_NAME = "recorder"
DEFAULT_FLUSH_PERIOD_S = 1.0
# Finishing must end before the lifecycle's forced exit after a stop signal.
FINISH_TIMEOUT_S = EXIT_GRACE_S * 0.8

log = logging.getLogger("refplan.recorder")


@dataclass(frozen=True)
class RecorderConfig:
    path: Path
    metadata: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES
    flush_period_s: float = DEFAULT_FLUSH_PERIOD_S  # wall clock: bounds loss on a crash


def recording_pattern(namespace: str) -> str:
    """The key expression of everything a system of `namespace` publishes."""
    return f"{KEY_ROOT}/{namespace}/**"


class _Recording:
    """The part files as the dispatcher thread drives them: records, or drops and says so."""

    def __init__(self, bus: Bus, config: RecorderConfig) -> None:
        self.bus = bus
        self.config = config
        self.path = config.path
        self.writer: RunWriter | None = None
        self.recorded = 0
        self.dropped = 0
        self.reason = ""
        self.last_stamp_ns = 0
        self.finished = threading.Event()
        self.closing = False

    def start(self) -> None:
        self._open(self.config.path)
        if self.writer is None:
            self._say()

    def status(self) -> RecorderStatus:
        return RecorderStatus(
            stamp_ns=self.writer.last_stamp_ns if self.writer else self.last_stamp_ns,
            state=RecordingState.RECORDING if self.writer else RecordingState.DROPPING,
            path=str(self.path),
            recorded=self.recorded,
            dropped=self.dropped,
            reason=self.reason,
        )

    def on_status_query(self, _query: RecorderStatusQuery, _key: str) -> RecorderStatus:
        return self.status()

    def write(self, key: str, payload: bytes, origin: Origin | None) -> None:
        # A sample already in flight when the subscription was undeclared may come after
        # the finish: the run is over, so it is dropped.
        if self.closing:
            return
        if self.writer is None:
            self.dropped += 1
            return
        try:
            self.writer.write(key, payload, origin)
        except (OSError, RecorderError) as error:
            self.dropped += 1
            self._give_up(error)
            return
        self.recorded += 1

    def flush(self) -> None:
        if self.writer is None:
            self._open(next_part(self.config.path))
            return
        try:
            self.writer.flush()
        except (OSError, RecorderError) as error:
            self._give_up(error)

    def finish(self) -> None:
        self.closing = True
        try:
            if self.writer is not None:
                self.writer.finish()
        except OSError as error:
            log.error("%s: cannot finish (%s); recovery reads what is on disk", self.path, error)
        finally:
            self.finished.set()

    def _open(self, path: Path) -> None:
        try:
            self.writer = RunWriter.create(
                path,
                metadata=self.config.metadata,
                chunk_size_bytes=self.config.chunk_size_bytes,
                last_stamp_ns=self.last_stamp_ns,
            )
        except RecorderError as error:
            self.reason = self.reason or str(error)
            return
        self.path = path
        if self.reason:
            log.warning(
                "recording again, to %s, after dropping %d messages (%s)",
                path,
                self.dropped,
                self.reason,
            )
            self.reason = ""
            self._say()

    def _give_up(self, error: Exception) -> None:
        assert self.writer is not None
        self.last_stamp_ns = self.writer.last_stamp_ns
        self.writer.abandon()
        self.writer = None
        detail = getattr(error, "strerror", None) or str(error)
        self.reason = f"{self.path}: write failed: {detail}"
        self._say()

    def _say(self) -> None:
        status = self.status()
        if status.state is RecordingState.DROPPING:
            log.error(
                "dropping messages: %s; trying a new part file every %g s",
                self.reason,
                self.config.flush_period_s,
            )
        try:
            self.bus.publish(RECORDER_STATUS, status)
        except Exception as error:  # the status is a courtesy; recording goes on
            log.warning("cannot publish the recorder status: %s", error)


def record(ctx: ServiceContext, config: RecorderConfig) -> None:
    """Record the bus of `ctx` to `config.path` (and later parts) until `ctx.stop`, then
    finish the file."""
    recording = _Recording(ctx.bus, config)
    dispatcher = ctx.bus.dispatcher
    recording.start()
    pattern = recording_pattern(ctx.bus.namespace)
    subscription = capture(ctx.bus, pattern, recording.write)
    ctx.bus.serve(RECORDER_STATUS_QUERY, recording.on_status_query)
    log.info("recording %s to %s", pattern, config.path)
    ctx.ready()
    while not ctx.stop.wait(config.flush_period_s):
        dispatcher.submit(recording.flush)
    subscription.undeclare()
    dispatcher.submit(recording.finish)
    if not recording.finished.wait(FINISH_TIMEOUT_S):
        raise RecorderError(f"{recording.path}: not finished within {FINISH_TIMEOUT_S:g} s")
    log.info(
        "finished %s: %d messages recorded, %d dropped",
        recording.path,
        recording.recorded,
        recording.dropped,
    )
