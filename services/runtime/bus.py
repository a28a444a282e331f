"""The typed bus: publish/subscribe and request/reply of schema messages.

`Bus` holds everything that does not depend on the transport: encoding, decoding,
malformed-input handling, typed error replies and the serial dispatcher. Subclasses
(`ZenohBus`, `MemoryBus`) move bytes.

Rules:
- Every callback and request handler of one bus runs on that bus's single dispatcher
  thread, in arrival order, so a service's logic is a sequential function of its inputs.
  Consequently a handler must not `request` a queryable served by the same bus.
- A payload that does not decode as the topic's type is logged with key and reason,
  counted in `malformed`, and, for a request, answered with `ErrorCode.MALFORMED`.
- A handler raising `ServiceError` replies with that error; any other exception is a bug:
  it is logged with its trace, answered with `ErrorCode.INTERNAL`, and serving goes on.
"""

from __future__ import annotations

import abc
import collections
import logging
import queue
import threading
import time
from collections.abc import Callable
from typing import Any, Self, TypeVar

from schemas.base import DEFAULT_NAMESPACE, Topic
from schemas.errors import ErrorCode, ErrorReply
from schemas.rpc import RPC_EXCHANGE, Exchange
from services.runtime.codec import DecodeError, decode, decode_any, encode

log = logging.getLogger("refplan.bus")

RETRY_PERIOD_S = 0.2
MAX_DETAIL_CHARS = 1000  # an error reply's detail; longer ones are cut, saying so
QUOTE_CHARS = 200  # of a bad value quoted in a message
MAX_MIRRORED_BYTES = 65_536  # of a refused request, in its `rpc/<service>` record


def quote(value: str, limit: int = QUOTE_CHARS) -> str:
    """`value` as repr for a message, cut after `limit` characters with its length
    said: a 10 MB name must not become a 10 MB error."""
    if len(value) <= limit:
        return repr(value)
    return f"{value[:limit]!r}... ({len(value):,} chars)"


M = TypeVar("M")  # a topic's message (or request) type
R = TypeVar("R")  # a queryable's success reply type

RawCallback = Callable[[str, bytes], None]
# A raw request handler returns (ok, payload): ok=False means payload is an ErrorReply.
RawHandler = Callable[[str, bytes], tuple[bool, bytes]]
LivelinessCallback = Callable[[str, bool], None]


def bounded(detail: str, limit: int = MAX_DETAIL_CHARS) -> str:
    """`detail` cut to about `limit` characters, saying how long it was, so an error
    reply never echoes an unbounded input (whatever the handler put in its message)."""
    if len(detail) <= limit:
        return detail
    return f"{detail[:limit]}... (detail cut: {len(detail):,} chars)"


class ServiceError(Exception):
    """Raised by a request handler to reply with a typed error."""

    def __init__(self, code: ErrorCode, detail: str) -> None:
        super().__init__(f"{code.value}: {detail}")
        self.code = code
        self.detail = detail


class RequestError(Exception):
    """A request was answered with an error, or not answered in time."""

    def __init__(self, reply: ErrorReply) -> None:
        super().__init__(f"{reply.key}: {reply.code.value}: {reply.detail}")
        self.reply = reply

    @property
    def code(self) -> ErrorCode:
        return self.reply.code


class Declaration(abc.ABC):
    """Something declared on the bus (subscription, queryable, token); undeclare to drop it."""

    @abc.abstractmethod
    def undeclare(self) -> None: ...


class Dispatcher:
    """One worker thread that runs submitted calls in order; `close` drains and joins."""

    def __init__(self, name: str) -> None:
        self._calls: queue.SimpleQueue[Callable[[], None] | None] = queue.SimpleQueue()
        self._pending = 0  # submitted, not yet finished
        self._idle = threading.Condition()
        self._thread = threading.Thread(target=self._run, name=f"dispatch-{name}", daemon=True)
        self._thread.start()

    def submit(self, call: Callable[[], None]) -> None:
        with self._idle:
            self._pending += 1
        self._calls.put(call)

    def hold(self) -> Callable[[], None]:
        """Count outside work done for this dispatcher (a request in flight whose answer
        will be submitted here) as pending until the returned release is called, so
        `busy` never shows a gap between a handler and the input its request brings."""
        with self._idle:
            self._pending += 1
        released = threading.Event()

        def release() -> None:
            if released.is_set():
                return
            released.set()
            with self._idle:
                self._pending -= 1
                self._idle.notify_all()

        return release

    @property
    def busy(self) -> bool:
        """Whether a call is queued or running (a handler may submit more meanwhile)."""
        with self._idle:
            return self._pending > 0

    def _run(self) -> None:
        while (call := self._calls.get()) is not None:
            try:
                call()
            except Exception:
                log.exception("callback failed")
            finally:
                with self._idle:
                    self._pending -= 1
                    self._idle.notify_all()

    def close(self, timeout_s: float = 5.0) -> None:
        self._calls.put(None)
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout_s)


class Bus(abc.ABC):
    """Typed messaging for one service. Use as a context manager; `close` never hangs."""

    def __init__(self, *, namespace: str = DEFAULT_NAMESPACE, service: str = "") -> None:
        self.namespace = namespace
        self.service = service
        self.malformed: collections.Counter[str] = collections.Counter()
        # The sim time of the message being handled: log records carry it.
        self.handling_stamp_ns = 0
        self.dispatcher = Dispatcher(service or "bus")

    # -- transport primitives -------------------------------------------------------------
    @abc.abstractmethod
    def put_raw(self, key: str, payload: bytes) -> None: ...

    @abc.abstractmethod
    def subscribe_raw(self, pattern: str, callback: RawCallback) -> Declaration:
        """Deliver every sample matching `pattern` to `callback` on the dispatcher."""

    @abc.abstractmethod
    def serve_raw(self, key: str, handler: RawHandler) -> Declaration: ...

    @abc.abstractmethod
    def request_raw(self, key: str, payload: bytes, timeout_s: float) -> tuple[bool, bytes] | None:
        """Send a request; (ok, payload) of the first reply, or None if none came in time."""

    @abc.abstractmethod
    def declare_token(self, key: str) -> Declaration: ...

    @abc.abstractmethod
    def watch_tokens(self, pattern: str, callback: LivelinessCallback) -> Declaration:
        """Call back (key, alive) for tokens already present and for each later change."""

    @abc.abstractmethod
    def _stop_inputs(self) -> None:
        """Undeclare every subscription, queryable and token of this bus."""

    @abc.abstractmethod
    def _close_transport(self) -> None: ...

    # -- typed layer ----------------------------------------------------------------------
    def key(self, topic: Topic[Any, Any], *fill: str) -> str:
        return topic.key(self.namespace, *fill)

    def publish(self, topic: Topic[M, Any], message: M, *fill: str) -> None:
        self.put_raw(self.key(topic, *fill), encode(message))

    def subscribe(
        self, topic: Topic[M, Any], callback: Callable[[M, str], None], *fill: str
    ) -> Declaration:
        """Deliver decoded messages of `topic` to `callback(message, key)`."""

        def on_sample(key: str, payload: bytes) -> None:
            try:
                message = decode(payload, topic.type)
            except DecodeError as error:
                self._reject(key, str(error))
                return
            self.handling_stamp_ns = message.stamp_ns
            callback(message, key)

        return self.subscribe_raw(self.key(topic, *fill), on_sample)

    def serve(self, topic: Topic[M, R], handler: Callable[[M, str], R], *fill: str) -> Declaration:
        """Answer requests of `topic` with `handler(request, key)` -> reply message."""

        def on_request(key: str, payload: bytes) -> tuple[bool, bytes]:
            ok, reply, stamp_ns = answer(key, payload)
            self._mirror(key, payload, ok, reply, stamp_ns)
            return ok, reply

        def answer(key: str, payload: bytes) -> tuple[bool, bytes, int]:
            try:
                request = decode(payload, topic.type)
            except DecodeError as error:
                self._reject(key, str(error))
                return False, self._error(ErrorCode.MALFORMED, str(error), key), 0
            self.handling_stamp_ns = request.stamp_ns
            try:
                return True, encode(handler(request, key)), request.stamp_ns
            except ServiceError as error:
                return False, self._error(error.code, error.detail, key), request.stamp_ns
            except Exception as error:
                log.exception("%s: request handler failed on %s", self.service, key)
                detail = f"{type(error).__name__}: {error}"
                return False, self._error(ErrorCode.INTERNAL, detail, key), request.stamp_ns

        return self.serve_raw(self.key(topic, *fill), on_request)

    def _mirror(self, key: str, request: bytes, ok: bool, reply: bytes, stamp_ns: int) -> None:
        """Publish the exchange on `rpc/<service>`, so recordings hold requests too.
        A request that is not JSON is recorded verbatim; a refused one past
        `MAX_MIRRORED_BYTES` only by its head (its reply says how long it was)."""
        if not ok and len(request) > MAX_MIRRORED_BYTES:
            as_json, verbatim = None, request[:MAX_DETAIL_CHARS]
        else:
            try:
                as_json, verbatim = decode_any(request), b""
            except DecodeError:
                as_json, verbatim = None, request
        exchange = Exchange(
            stamp_ns=stamp_ns,
            service=self.service,
            key=key,
            ok=ok,
            request=as_json,
            request_bytes=verbatim,
            reply=decode_any(reply),
        )
        self.publish(RPC_EXCHANGE, exchange, self.service or "anonymous")

    def request(self, topic: Topic[M, R], request: M, *fill: str, timeout_s: float = 5.0) -> R:
        """Send `request`, return the decoded reply, or raise RequestError (typed):
        UNAVAILABLE when nothing serves the key (the query ends at once), TIMEOUT when a
        server took it but did not answer in time."""
        key = self.key(topic, *fill)
        started = time.monotonic()
        answer = self.request_raw(key, encode(request), timeout_s)
        if answer is None:
            if time.monotonic() - started < timeout_s * 0.9:
                raise RequestError(
                    ErrorReply(
                        code=ErrorCode.UNAVAILABLE, key=key, detail="nothing serves this key now"
                    )
                )
            raise RequestError(
                ErrorReply(
                    code=ErrorCode.TIMEOUT, key=key, detail=f"no reply within {timeout_s:g} s"
                )
            )
        ok, payload = answer
        try:
            if ok:
                reply: R = decode(payload, topic.reply)
                return reply
            raise RequestError(decode(payload, ErrorReply))
        except DecodeError as error:
            raise RequestError(
                ErrorReply(code=ErrorCode.MALFORMED, key=key, detail=f"undecodable reply: {error}")
            ) from None

    def request_until_served(
        self,
        topic: Topic[M, R],
        request: M,
        *fill: str,
        timeout_s: float = 5.0,
        patience_s: float = 30.0,
    ) -> R:
        """`request`, retried while the server is missing or silent (it may be restarting)
        for up to `patience_s`; any other error is raised at once."""
        deadline = time.monotonic() + patience_s
        while True:
            try:
                return self.request(topic, request, *fill, timeout_s=timeout_s)
            except RequestError as error:
                transient = error.code in (ErrorCode.UNAVAILABLE, ErrorCode.TIMEOUT)
                if not transient or time.monotonic() > deadline:
                    raise
                log.info("%s: %s; retrying", error.reply.key, error.reply.detail)
                time.sleep(RETRY_PERIOD_S)

    def _error(self, code: ErrorCode, detail: str, key: str) -> bytes:
        return encode(ErrorReply(code=code, detail=bounded(detail), service=self.service, key=key))

    def _reject(self, key: str, reason: str) -> None:
        self.malformed[key] += 1
        count = self.malformed[key]
        # The first few of each key in full, then a reminder every 1000 so a flood of
        # garbage cannot flood the log.
        if count <= 10 or count % 1000 == 0:
            log.warning(
                "%s: malformed payload #%d on %s: %s",
                self.service or "bus",
                count,
                key,
                reason[:300],
            )

    def close(self) -> None:
        """Stop inputs, finish the calls already queued, then close the transport."""
        self._stop_inputs()
        self.dispatcher.close()
        self._close_transport()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
