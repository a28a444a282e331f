"""Requests issued without blocking the dispatcher: the answer comes back as an input.

A service whose handler must ask another service (the executor asks the planner, the
robot asks the kb) issues the request here; a worker thread waits for the reply and
submits `on_reply(reply)` or `on_error(error)` to the bus's dispatcher, so the answer is
handled like any other input, in order, one at a time, and cancels, deltas and status
queries are answered while the other service works.

Rules:
- While a request is in flight the dispatcher counts as busy (`Dispatcher.hold`), so
  `MemoryNetwork.settle` waits for the answer to be handled.
- A request answered UNAVAILABLE or TIMEOUT (the server restarting or busy) is sent again
  every `RETRY_PERIOD_S` until `patience_s` has passed; then the last error is delivered.
  Any other error is delivered at once.
- `abandon()` stops retrying and drops the answer: nothing is submitted any more.
"""

from __future__ import annotations

import functools
import logging
import threading
import time
from collections.abc import Callable
from typing import TypeVar

from schemas.base import Topic
from schemas.errors import ErrorCode, ErrorReply
from services.runtime.bus import RETRY_PERIOD_S, Bus, RequestError

log = logging.getLogger("refplan.inflight")

TRANSIENT = frozenset({ErrorCode.UNAVAILABLE, ErrorCode.TIMEOUT})

M = TypeVar("M")  # the request type of the topic
R = TypeVar("R")  # its success reply type


class Inflight:
    """One request in flight; `attempts` counts how often it was sent."""

    def __init__(self, key: str) -> None:
        self.key = key
        self.attempts = 0
        self._abandoned = threading.Event()

    def abandon(self) -> None:
        """Stop retrying; the answer, if one still comes, is dropped."""
        self._abandoned.set()

    @property
    def abandoned(self) -> bool:
        return self._abandoned.is_set()

    def wait_before_retry(self) -> None:
        self._abandoned.wait(RETRY_PERIOD_S)


def request_in_background(
    bus: Bus,
    topic: Topic[M, R],
    request: M,
    *fill: str,
    on_reply: Callable[[R], None],
    on_error: Callable[[RequestError], None],
    timeout_s: float = 5.0,
    patience_s: float = 0.0,
) -> Inflight:
    """Send `request` from a worker thread; deliver its answer on the dispatcher."""
    inflight = Inflight(bus.key(topic, *fill))
    release = bus.dispatcher.hold()

    def deliver(call: Callable[[], None]) -> None:
        if not inflight.abandoned:
            bus.dispatcher.submit(call)

    def work() -> None:
        try:
            reply = _ask(bus, topic, request, fill, inflight, timeout_s, patience_s)
        except RequestError as error:
            deliver(functools.partial(on_error, error))
        except Exception as error:  # the bus closing under the request, or a bug
            log.warning("%s: request failed: %s: %s", inflight.key, type(error).__name__, error)
            failed = RequestError(
                ErrorReply(code=ErrorCode.INTERNAL, key=inflight.key, detail=str(error))
            )
            deliver(functools.partial(on_error, failed))
        else:
            deliver(functools.partial(on_reply, reply))
        finally:
            release()

    threading.Thread(target=work, name=f"request-{topic.path}", daemon=True).start()
    return inflight


def _ask(
    bus: Bus,
    topic: Topic[M, R],
    request: M,
    fill: tuple[str, ...],
    inflight: Inflight,
    timeout_s: float,
    patience_s: float,
) -> R:
    give_up = time.monotonic() + patience_s
    while True:
        inflight.attempts += 1
        try:
            return bus.request(topic, request, *fill, timeout_s=timeout_s)
        except RequestError as error:
            if error.code not in TRANSIENT or inflight.abandoned or time.monotonic() >= give_up:
                raise
            log.info("%s: %s; retrying", error.reply.key, error.reply.detail)
        inflight.wait_before_retry()
