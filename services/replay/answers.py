"""Stand-ins for the services replay does not rebuild: each request a rebuilt service asks
them is answered with the reply recorded for the same request.

"The same request" is the same key path and the same JSON apart from `stamp_ns`; identical
requests are answered in recorded order. A request never asked in the recording means the
replay diverged: it is answered INVALID, saying so, and counted.
"""

from __future__ import annotations

import collections
import json
import threading

import msgspec

from schemas.errors import ErrorCode, ErrorReply
from schemas.rpc import Exchange
from services.runtime.codec import encode

Answer = tuple[bool, bytes]


def request_identity(path: str, request: object, request_bytes: bytes) -> str:
    """The key path and the request's JSON without its stamp (or its bytes, if not JSON)."""
    if isinstance(request, dict):
        request = {k: v for k, v in request.items() if k != "stamp_ns"}
    if request is None and request_bytes:
        return f"{path} bytes:{request_bytes.hex()}"
    return f"{path} {json.dumps(request, sort_keys=True)}"


class RecordedAnswers:
    """Recorded replies by request; `answer` is safe to call from any dispatcher."""

    def __init__(self) -> None:
        self._replies: dict[str, collections.deque[Answer]] = collections.defaultdict(
            collections.deque
        )
        self._lock = threading.Lock()
        self.diverged: list[str] = []  # requests with no recorded reply left

    def add(self, path: str, exchange: Exchange) -> None:
        identity = request_identity(path, exchange.request, exchange.request_bytes)
        self._replies[identity].append((exchange.ok, msgspec.json.encode(exchange.reply)))

    def answer(self, path: str, key: str, payload: bytes) -> Answer:
        try:
            request: object = msgspec.json.decode(payload)
        except msgspec.DecodeError:
            request = None
        identity = request_identity(path, request, payload if request is None else b"")
        with self._lock:
            replies = self._replies.get(identity)
            if replies:
                return replies.popleft()
            self.diverged.append(identity)
        detail = f"replay diverged: this request was not asked in the recording: {identity}"
        return False, encode(ErrorReply(code=ErrorCode.INVALID, detail=detail, key=key))
