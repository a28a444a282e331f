"""The service adapter over an in-memory bus: ready after subscribing, finish on stop."""

from __future__ import annotations

import threading
from pathlib import Path

from schemas.clock import CLOCK, Clock
from schemas.health import HEALTH
from services.recorder.recovery import Completeness, RecordingScan
from services.recorder.service import SERVICE_NAME, RecorderConfig, record
from services.runtime.lifecycle import ServiceContext
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.recorder.runs import NAMESPACE
from tests.support.waiting import wait_for


def test_records_from_ready_until_stop_then_finishes(tmp_path: Path) -> None:
    network = MemoryNetwork()
    path = tmp_path / "run.mcap"
    recorder_bus = MemoryBus(network, namespace=NAMESPACE, service=SERVICE_NAME)
    ctx = ServiceContext(name=SERVICE_NAME, bus=recorder_bus)
    config = RecorderConfig(path=path, chunk_size_bytes=256, flush_period_s=0.05)
    failures: list[BaseException] = []

    def run() -> None:
        try:
            record(ctx, config)
        except BaseException as error:
            failures.append(error)

    thread = threading.Thread(target=run)
    thread.start()
    token = HEALTH.key(NAMESPACE, SERVICE_NAME)
    wait_for(lambda: network.tokens.get(token, 0) > 0, 5, "the recorder to be ready")
    with MemoryBus(network, namespace=NAMESPACE, service="sim") as sim:
        for step in range(1, 51):
            sim.publish(CLOCK, Clock(stamp_ns=step, step=step, dt_ns=1))
        # The timed flush puts even the open chunk on disk while the run goes on.
        wait_for(lambda: len(RecordingScan(path).read_all()) == 50, 5, "a timed flush")
        sim.publish(CLOCK, Clock(stamp_ns=51, step=51, dt_ns=1))
        ctx.stop.set()
        thread.join(5)
    assert not thread.is_alive() and not failures
    recorder_bus.close()
    scan = RecordingScan(path)
    steps = [m.log_time_ns for m in scan.read_all()]
    assert scan.completeness is Completeness.FINISHED
    assert steps == list(range(1, 52))
