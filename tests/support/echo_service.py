"""A test double of a service: serves `test/echo` (a Clock in, the same Clock back) and
counts what it received. Run as `python -m tests.support.echo_service NAME`."""

from __future__ import annotations

import sys

from schemas.base import Kind, Topic
from schemas.clock import Clock
from schemas.errors import ErrorCode
from services.runtime.bus import ServiceError
from services.runtime.lifecycle import ServiceContext, run_service

ECHO = Topic("test/echo/*", Clock, kind=Kind.QUERYABLE, reply=Clock)
TICKS = Topic("test/ticks/*", Clock)


def main(ctx: ServiceContext) -> None:
    received = 0

    def on_tick(message: Clock, key: str) -> None:
        nonlocal received
        received += 1

    def on_echo(request: Clock, key: str) -> Clock:
        if request.step < 0:
            raise ServiceError(ErrorCode.INVALID, f"step must be >= 0, got {request.step}")
        return Clock(step=request.step, dt_ns=received, stamp_ns=request.stamp_ns)

    ctx.bus.subscribe(TICKS, on_tick, ctx.name)
    ctx.bus.serve(ECHO, on_echo, ctx.name)
    ctx.ready()
    ctx.stop.wait()


if __name__ == "__main__":
    sys.exit(run_service(sys.argv[1] if len(sys.argv) > 1 else "echo", main))
