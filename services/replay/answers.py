"""Stand-ins for the services replay does not rebuild: each request a rebuilt service asks
them is answered with the reply recorded for the same request, after publishing what the
service published while answering it in the recording (`Reply.published`: the skill server
publishes a skill's start as it accepts the call, its end as it accepts a cancel).

"The same request" is the same key path and the same request once decoded as the topic's
type (so a field added since the recording, at its default, still matches), `stamp_ns`
aside; identical requests are answered in recorded order. A request never asked in the recording means the
replay diverged: it is answered INVALID, saying so, and counted; unless its asker's process
ended in the recording before the request got through (killed right after deciding it):
then `gate` holds that answer until the replayed process ends too, and it is forgiven.
"""

from __future__ import annotations

import collections
import contextlib
import json
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import msgspec

from schemas.errors import ErrorCode, ErrorReply
from schemas.rpc import Exchange
from services.runtime.codec import DecodeError, decode, encode

Answer = tuple[bool, bytes]
Publish = Callable[[str, bytes], None]


@dataclass(frozen=True)
class Published:
    path: str  # the topic's
    key: str
    payload: bytes


@dataclass(frozen=True)
class Reply:
    ok: bool
    payload: bytes
    published: tuple[Published, ...] = ()  # in recorded order


def request_identity(
    path: str, request: object, request_bytes: bytes, request_type: Any = None
) -> str:
    """The key path and the request as `request_type` (as recorded if it is not one),
    without its stamp; its bytes if it is not JSON."""
    if request is None and request_bytes:
        return f"{path} bytes:{request_bytes.hex()}"
    if request_type is not None:
        with contextlib.suppress(DecodeError):
            request = msgspec.to_builtins(decode(msgspec.json.encode(request), request_type))
    if isinstance(request, dict):
        request = {k: v for k, v in request.items() if k != "stamp_ns"}
    return f"{path} {json.dumps(request, sort_keys=True)}"


class RecordedAnswers:
    """Recorded replies by request; `answer` is safe to call from any dispatcher."""

    def __init__(self, request_types: Mapping[str, Any] | None = None) -> None:
        self.request_types = dict(request_types or {})  # by topic path
        self._replies: dict[str, collections.deque[Reply]] = collections.defaultdict(
            collections.deque
        )
        self._lock = threading.Lock()
        self.diverged: list[str] = []  # requests with no recorded reply left
        self.published: collections.Counter[str] = collections.Counter()  # by topic path
        self._unmatched: collections.Counter[bytes] = collections.Counter()  # by request

    def unmatched(self, payload: bytes) -> bool:
        """Whether the request `payload` was just answered as never asked in the recording
        (each such answer is told once)."""
        with self._lock:
            if self._unmatched[payload] <= 0:
                return False
            self._unmatched[payload] -= 1
            return True

    def forgive(self, path: str, payload: bytes) -> None:
        """The asker of `payload` died with it: it never reached the recorded server, so it
        is no divergence."""
        try:
            request: object = msgspec.json.decode(payload)
        except msgspec.DecodeError:
            request = None
        identity = request_identity(
            path, request, payload if request is None else b"", self.request_types.get(path)
        )
        with self._lock:
            if identity in self.diverged:
                self.diverged.remove(identity)

    def add(self, path: str, exchange: Exchange, published: tuple[Published, ...] = ()) -> None:
        identity = request_identity(
            path, exchange.request, exchange.request_bytes, self.request_types.get(path)
        )
        reply = Reply(exchange.ok, msgspec.json.encode(exchange.reply), published)
        self._replies[identity].append(reply)

    def answer(self, path: str, key: str, payload: bytes, publish: Publish) -> Answer:
        try:
            request: object = msgspec.json.decode(payload)
        except msgspec.DecodeError:
            request = None
        identity = request_identity(
            path, request, payload if request is None else b"", self.request_types.get(path)
        )
        with self._lock:
            replies = self._replies.get(identity)
            reply = replies.popleft() if replies else None
            if reply is None:
                self.diverged.append(identity)
                self._unmatched[payload] += 1
        if reply is not None:
            for message in reply.published:
                publish(message.key, message.payload)
                with self._lock:
                    self.published[message.path] += 1
            return reply.ok, reply.payload
        detail = f"replay diverged: this request was not asked in the recording: {identity}"
        return False, encode(ErrorReply(code=ErrorCode.INVALID, detail=detail, key=key))
