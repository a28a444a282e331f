"""A small, fixed run of messages of several types, the stamps the recorder must give them,
and a way to record it over the in-memory bus."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from schemas.camera import CAMERA_IMAGE, CompressedImage, Time
from schemas.clock import CLOCK, Clock
from schemas.log import LOG, LogLevel, LogRecord
from schemas.world import KB_DELTA, DeltaCause, Fact, WorldDelta
from services.recorder.provenance import RUN_METADATA
from services.recorder.service import recording_pattern
from services.recorder.writer import RunWriter
from services.runtime.codec import encode
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.support.waiting import wait_for

NAMESPACE = "default"
DT_NS = 10_000_000
JPEG_BYTES = bytes(range(256)) * 8  # stands in for a frame: the recorder never decodes it
UNKNOWN_KEY = f"refplan/{NAMESPACE}/nobody/knows/this"
GARBAGE = b"\xff\xfe not json \x00"
METADATA = {RUN_METADATA: {"run_id": "test-run", "stack": "test"}}


@dataclass(frozen=True)
class Sent:
    key: str
    payload: bytes
    log_time_ns: int  # what the recorder must stamp it with


def sample_run(steps: int = 30) -> list[Sent]:
    """Clock ticks, a camera frame every 10 steps, a KB delta, an unstamped log record
    (it takes the last stamp seen), JSON and garbage on a key outside the table."""
    sent: list[Sent] = []
    for step in range(1, steps + 1):
        stamp_ns = step * DT_NS
        clock = Clock(stamp_ns=stamp_ns, step=step, dt_ns=DT_NS)
        sent.append(Sent(CLOCK.key(NAMESPACE), encode(clock), stamp_ns))
        if step % 10 == 0:
            frame = CompressedImage(
                stamp_ns=stamp_ns,
                timestamp=Time.from_ns(stamp_ns),
                frame_id="front_optical",
                data=JPEG_BYTES,
                format="jpeg",
                step=step,
            )
            sent.append(Sent(CAMERA_IMAGE.key(NAMESPACE, "front"), encode(frame), stamp_ns))
    delta = WorldDelta(
        stamp_ns=steps * DT_NS,
        revision=1,
        added=(Fact(predicate="position", args=("cup1", "shelf")),),
        cause=DeltaCause.PERCEPTION,
    )
    last_ns = steps * DT_NS
    sent.append(Sent(KB_DELTA.key(NAMESPACE), encode(delta), last_ns))
    log = LogRecord(service="kb", level=LogLevel.INFO, message="revision 1")
    sent.append(Sent(LOG.key(NAMESPACE, "kb"), encode(log), last_ns))
    sent.append(Sent(UNKNOWN_KEY, b'{"anything": [1, 2]}', last_ns))
    sent.append(Sent(UNKNOWN_KEY, GARBAGE, last_ns))
    sent.append(Sent(CLOCK.key(NAMESPACE), GARBAGE, last_ns))
    return sent


def record_over_memory_bus(path: Path, sent: list[Sent], chunk_size_bytes: int = 1024) -> None:
    network = MemoryNetwork()
    writer = RunWriter.create(path, metadata=METADATA, chunk_size_bytes=chunk_size_bytes)
    recorder = MemoryBus(network, namespace=NAMESPACE, service="recorder")
    recorder.subscribe_raw(recording_pattern(NAMESPACE), writer.write)
    with MemoryBus(network, namespace=NAMESPACE, service="sim") as sim:
        for message in sent:
            sim.put_raw(message.key, message.payload)
    wait_for(lambda: writer.message_count == len(sent), 5, "every message to be written")
    recorder.close()
    writer.finish()
