"""An in-memory bus with the same interface as ZenohBus, for contract tests.

Several `MemoryBus` objects attached to one `MemoryNetwork` behave like services on one
router: a put reaches every matching subscriber's dispatcher, a request is served by the
first matching queryable on its own dispatcher, tokens are seen by watchers.
"""

from __future__ import annotations

import concurrent.futures
import functools
import threading
import time
from collections.abc import Callable

from schemas.base import DEFAULT_NAMESPACE
from services.runtime.bus import Bus, Declaration, LivelinessCallback, RawCallback, RawHandler
from services.runtime.keyexpr import matches


class MemoryNetwork:
    """The shared medium: subscriptions, queryables and tokens of every attached bus."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.subscribers: list[tuple[str, MemoryBus, RawCallback]] = []
        self.queryables: list[tuple[str, MemoryBus, RawHandler]] = []
        self.tokens: dict[str, int] = {}
        self.watchers: list[tuple[str, MemoryBus, LivelinessCallback]] = []
        self.buses: list[MemoryBus] = []

    def settle(self, timeout_s: float = 30.0) -> None:
        """Wait until no bus has work queued or running: every consequence of what was
        sent so far has been handled. Raises TimeoutError naming the busy buses."""
        deadline = time.monotonic() + timeout_s
        while True:
            with self.lock:
                busy = [b.service for b in self.buses if b.dispatcher.busy]
            if not busy:
                return
            if time.monotonic() > deadline:
                raise TimeoutError(f"buses still busy after {timeout_s:g} s: {', '.join(busy)}")
            time.sleep(0.001)


class _Entry(Declaration):
    def __init__(self, remove: Callable[[], None]) -> None:
        self._remove: Callable[[], None] | None = remove

    def undeclare(self) -> None:
        remove, self._remove = self._remove, None
        if remove is not None:
            remove()


class MemoryBus(Bus):
    def __init__(
        self, network: MemoryNetwork, *, namespace: str = DEFAULT_NAMESPACE, service: str = ""
    ) -> None:
        super().__init__(namespace=namespace, service=service)
        self.network = network
        self._entries: list[_Entry] = []
        with network.lock:
            network.buses.append(self)

    def _register(self, table: list, item: tuple) -> Declaration:  # type: ignore[type-arg]
        with self.network.lock:
            table.append(item)

        def remove() -> None:
            with self.network.lock:
                if item in table:
                    table.remove(item)

        entry = _Entry(remove)
        self._entries.append(entry)
        return entry

    def put_raw(self, key: str, payload: bytes) -> None:
        with self.network.lock:
            targets = [
                (bus, cb) for pattern, bus, cb in self.network.subscribers if matches(pattern, key)
            ]
        for bus, callback in targets:
            bus.dispatcher.submit(functools.partial(callback, key, payload))

    def subscribe_raw(self, pattern: str, callback: RawCallback) -> Declaration:
        return self._register(self.network.subscribers, (pattern, self, callback))

    def serve_raw(self, key: str, handler: RawHandler) -> Declaration:
        return self._register(self.network.queryables, (key, self, handler))

    def request_raw(self, key: str, payload: bytes, timeout_s: float) -> tuple[bool, bytes] | None:
        with self.network.lock:
            found = [
                (bus, h) for pattern, bus, h in self.network.queryables if matches(pattern, key)
            ]
        if not found:
            return None
        bus, handler = found[0]
        future: concurrent.futures.Future[tuple[bool, bytes]] = concurrent.futures.Future()

        def answer() -> None:
            try:
                future.set_result(handler(key, payload))
            except Exception as error:
                future.set_exception(error)

        bus.dispatcher.submit(answer)
        try:
            return future.result(timeout=timeout_s)
        except concurrent.futures.TimeoutError:
            return None

    def declare_token(self, key: str) -> Declaration:
        self._set_token(key, +1)
        entry = _Entry(lambda: self._set_token(key, -1))
        self._entries.append(entry)
        return entry

    def _set_token(self, key: str, change: int) -> None:
        with self.network.lock:
            before = self.network.tokens.get(key, 0)
            after = before + change
            self.network.tokens[key] = after
            watchers = [(b, cb) for p, b, cb in self.network.watchers if matches(p, key)]
        if (before == 0) != (after == 0):
            for bus, callback in watchers:
                bus.dispatcher.submit(functools.partial(callback, key, after > 0))

    def watch_tokens(self, pattern: str, callback: LivelinessCallback) -> Declaration:
        with self.network.lock:
            alive = sorted(
                k for k, n in self.network.tokens.items() if n > 0 and matches(pattern, k)
            )
        for key in alive:
            self.dispatcher.submit(functools.partial(callback, key, True))
        return self._register(self.network.watchers, (pattern, self, callback))

    def _stop_inputs(self) -> None:
        for entry in reversed(self._entries):
            entry.undeclare()
        self._entries.clear()

    def _close_transport(self) -> None:
        pass
