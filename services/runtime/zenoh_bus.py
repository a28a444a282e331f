"""The bus over one Zenoh session.

Zenoh calls back on its own threads; every callback here only hands the sample to the
bus's dispatcher, so service logic never runs concurrently with itself.

Every key is published through an advanced publisher that caches its last
`PUBLISHER_CACHE_SAMPLES` samples and numbers them: a recorder that restarts fetches what
it missed from those caches and tells samples apart by their number
(`services.recorder.capture`). Plain subscribers see plain samples. A payload larger than
`PUBLISHER_CACHE_MAX_PAYLOAD_BYTES` (a camera frame, a flood of garbage echoed back) is put
plainly, uncached, so the caches stay bounded (at most 8 MiB per key).
"""

from __future__ import annotations

import contextlib
import logging
import threading

import zenoh
import zenoh.ext

from schemas.base import DEFAULT_NAMESPACE
from services.runtime.bus import (
    Bus,
    Declaration,
    LivelinessCallback,
    RawCallback,
    RawHandler,
)
from services.runtime.config import client_config_json

# Per key: at the clock's 20 Hz, more than 12 s of ticks; far more of every rarer message.
PUBLISHER_CACHE_SAMPLES = 256
PUBLISHER_CACHE_MAX_PAYLOAD_BYTES = 32 * 1024

log = logging.getLogger("refplan.bus")


class _Declared(Declaration):
    def __init__(self, entity: object) -> None:
        self._entity = entity

    def undeclare(self) -> None:
        entity, self._entity = self._entity, None
        if entity is not None:
            entity.undeclare()  # type: ignore[attr-defined]


class ZenohBus(Bus):
    def __init__(
        self,
        config_json: str | None = None,
        *,
        namespace: str = DEFAULT_NAMESPACE,
        service: str = "",
    ) -> None:
        super().__init__(namespace=namespace, service=service)
        self.session = zenoh.open(zenoh.Config.from_json5(config_json or client_config_json()))
        self._declared: list[_Declared] = []
        self._publishers: dict[str, zenoh.ext.AdvancedPublisher] = {}
        self._publishers_lock = threading.Lock()
        self._closed = False

    def _keep(self, entity: object) -> Declaration:
        declared = _Declared(entity)
        self._declared.append(declared)
        return declared

    def put_raw(self, key: str, payload: bytes) -> None:
        if len(payload) > PUBLISHER_CACHE_MAX_PAYLOAD_BYTES:
            self.session.put(key, payload)
            return
        with self._publishers_lock:  # publishers are used from several threads
            publisher = self._publishers.get(key)
            if publisher is None:
                publisher = zenoh.ext.declare_advanced_publisher(
                    self.session,
                    key,
                    cache=zenoh.ext.CacheConfig(max_samples=PUBLISHER_CACHE_SAMPLES),
                    # Numbers the samples (no heartbeat): the origin a recorder keeps.
                    sample_miss_detection=zenoh.ext.MissDetectionConfig(
                        heartbeat=None, sporadic_heartbeat=None
                    ),
                )
                self._publishers[key] = publisher
        publisher.put(payload)

    def subscribe_raw(self, pattern: str, callback: RawCallback) -> Declaration:
        submit = self.dispatcher.submit

        def on_sample(sample: zenoh.Sample) -> None:
            key, payload = str(sample.key_expr), sample.payload.to_bytes()
            submit(lambda: callback(key, payload))

        return self._keep(self.session.declare_subscriber(pattern, on_sample))

    def serve_raw(self, key: str, handler: RawHandler) -> Declaration:
        submit = self.dispatcher.submit

        def on_query(query: zenoh.Query) -> None:
            def answer() -> None:
                payload = query.payload.to_bytes() if query.payload is not None else b""
                ok, reply = handler(str(query.key_expr), payload)
                if ok:
                    query.reply(key, reply)
                else:
                    query.reply_err(reply, encoding=zenoh.Encoding.APPLICATION_JSON)
                query.drop()  # type: ignore[no-untyped-call]  # finalise now: the querier need not wait for its timeout

            submit(answer)

        return self._keep(self.session.declare_queryable(key, on_query, complete=True))

    def request_raw(self, key: str, payload: bytes, timeout_s: float) -> tuple[bool, bytes] | None:
        """The first reply; None when none came in time. A server's error reply is JSON
        (and says so in its encoding); an error Zenoh makes itself (its query timeout,
        the text `Timeout`, from this session or the router) means no server answered,
        so it never reaches the decoder as a typed error."""
        replies = self.session.get(key, payload=payload, timeout=timeout_s)
        for reply in replies:
            if reply.ok is not None:
                return True, reply.ok.payload.to_bytes()
            if reply.err is not None:
                if reply.err.encoding == zenoh.Encoding.APPLICATION_JSON:
                    return False, reply.err.payload.to_bytes()
                log.info("%s: zenoh: %s", key, reply.err.payload.to_bytes()[:200])
        return None

    def declare_token(self, key: str) -> Declaration:
        return self._keep(self.session.liveliness().declare_token(key))

    def watch_tokens(self, pattern: str, callback: LivelinessCallback) -> Declaration:
        submit = self.dispatcher.submit

        def on_change(sample: zenoh.Sample) -> None:
            key, alive = str(sample.key_expr), sample.kind == zenoh.SampleKind.PUT
            submit(lambda: callback(key, alive))

        return self._keep(
            self.session.liveliness().declare_subscriber(pattern, on_change, history=True)
        )

    def alive_tokens(self, pattern: str, timeout_s: float = 1.0) -> set[str]:
        """The keys of the tokens alive now (a liveliness query)."""
        found: set[str] = set()
        for reply in self.session.liveliness().get(pattern, timeout=timeout_s):
            if reply.ok is not None:
                found.add(str(reply.ok.key_expr))
        return found

    def _stop_inputs(self) -> None:
        # Undeclare callbacks before closing: a session closed with live callback
        # declarations can hang the interpreter at exit (NOTES).
        for declared in self._declared:
            with contextlib.suppress(zenoh.ZError):
                declared.undeclare()
        self._declared.clear()

    def _close_transport(self) -> None:
        if not self._closed:
            self._closed = True
            with self._publishers_lock:
                publishers, self._publishers = list(self._publishers.values()), {}
            for publisher in publishers:
                with contextlib.suppress(zenoh.ZError):
                    publisher.undeclare()  # type: ignore[no-untyped-call]
            self.session.close()  # type: ignore[no-untyped-call]


__all__ = ["ZenohBus"]
