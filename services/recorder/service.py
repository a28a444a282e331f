"""The bus adapter: every sample under `refplan/<namespace>/` goes to the `RunWriter`.

Rules:
- The file exists, with its metadata, before the subscription; the service declares
  itself ready only once the subscription exists, so whatever the supervisor starts after
  it is recorded from its first message. (Liveliness tokens are not samples: `health/*`
  is not recorded.)
- Writes, timed flushes and the final `finish()` all run on the bus's dispatcher thread,
  in order, so the writer is never used from two threads and every sample delivered
  before the stop is in the file.
- A write that fails (disk full, ...) stops the service with an error instead of
  recording a run with holes.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from schemas.base import KEY_ROOT
from services.recorder.errors import RecorderError
from services.recorder.writer import DEFAULT_CHUNK_SIZE_BYTES, RunWriter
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
    """The writer as the dispatcher thread drives it; keeps the first failure."""

    def __init__(self, writer: RunWriter, stop: threading.Event) -> None:
        self.writer = writer
        self.failure: Exception | None = None
        self.finished = threading.Event()
        self._stop = stop

    def write(self, key: str, payload: bytes) -> None:
        # A sample already in flight when the subscription was undeclared may come after
        # the finish: the run is over, so it is dropped.
        if not self.writer.finished:
            self._guarded(lambda: self.writer.write(key, payload))

    def flush(self) -> None:
        self._guarded(self.writer.flush)

    def finish(self) -> None:
        try:
            self.writer.finish()
        except OSError as error:
            self.failure = self.failure or error
        finally:
            self.finished.set()

    def _guarded(self, call: Callable[[], None]) -> None:
        if self.failure is not None:
            return
        try:
            call()
        except (OSError, RecorderError) as error:
            self.failure = error
            self._stop.set()


def record(ctx: ServiceContext, config: RecorderConfig) -> None:
    """Record the bus of `ctx` to `config.path` until `ctx.stop`, then finish the file."""
    writer = RunWriter.create(
        config.path, metadata=config.metadata, chunk_size_bytes=config.chunk_size_bytes
    )
    recording = _Recording(writer, ctx.stop)
    dispatcher = ctx.bus.dispatcher
    pattern = recording_pattern(ctx.bus.namespace)
    subscription = ctx.bus.subscribe_raw(pattern, recording.write)
    log.info("recording %s to %s", pattern, config.path)
    ctx.ready()
    while not ctx.stop.wait(config.flush_period_s):
        dispatcher.submit(recording.flush)
    subscription.undeclare()
    dispatcher.submit(recording.finish)
    if not recording.finished.wait(FINISH_TIMEOUT_S):
        raise RecorderError(f"{config.path}: not finished within {FINISH_TIMEOUT_S:g} s")
    if recording.failure is not None:
        raise RecorderError(f"{config.path}: recording failed: {recording.failure}")
    log.info("finished %s: %d messages", config.path, writer.message_count)
