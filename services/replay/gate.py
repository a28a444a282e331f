"""Replies between rebuilt services are inputs too: each is handed to the service that asked
only when the feed reaches the place where the recording has it.

Why: a service that asks another in the background goes on taking inputs meanwhile (the
executor takes the robot's clock while Fast Downward plans, and stamps the skill deadlines
it then sets from it). Replayed, the planner answers at once, between two fed inputs; held
back to its recorded place, the answer meets the clock where it met it in the run.

Rules:
- A request is held only if an exchange with the same identity (`answers.request_identity`)
  is still ahead in the feed; one never recorded, or asked after the feed passed all of its
  kind, is answered at once (replay has diverged, or a client of the run asked it).
- Identical requests pair with recorded exchanges in order.
- `open_all` (the feed is over) lets every held reply go.
- `settled` tells the feeder when the rebuilt services can make no more progress without
  the feed: every busy bus waits only for held replies.
"""

from __future__ import annotations

import collections
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import msgspec

from schemas.catalogue import topic_for_key
from schemas.errors import ErrorCode, ErrorReply
from services.replay.answers import RecordedAnswers, request_identity
from services.runtime.codec import encode
from services.runtime.memory_bus import MemoryBus, MemoryNetwork


@dataclass
class _Held:
    asker: str
    on_dispatcher: bool
    released: bool = False
    bus: object = None  # for an unmatched stand-in answer: the asking bus
    dropped: bool = False  # ... which ended before the answer went


class ReplyGate:
    def __init__(self, recorded: Iterable[str]) -> None:
        self._changed = threading.Condition()
        self._ahead: collections.Counter[str] = collections.Counter(recorded)
        self._reached: collections.Counter[str] = collections.Counter()  # none was waiting
        self._waiting: dict[str, list[_Held]] = collections.defaultdict(list)
        self._opened = False
        self._unmatched: list[_Held] = []  # stand-in answers held for their asker's end
        self._stopped: list[object] = []  # buses of ended processes
        # Held requests per asking bus: on its dispatcher thread (its handler waits) or not
        # (a background request: the dispatcher goes on, but stays held). A request leaves
        # these counts the moment it is released, so `settled` never takes a released
        # reply that is still on its way for a held one.
        self.held_on_dispatcher: collections.Counter[str] = collections.Counter()
        self.held_in_background: collections.Counter[str] = collections.Counter()

    def reach(self, identity: str) -> None:
        """The feed reached a recorded exchange: its reply may go."""
        with self._changed:
            self._ahead[identity] -= 1
            if self._waiting[identity]:
                self._release(self._waiting[identity].pop(0))
            else:
                self._reached[identity] += 1

    def open_all(self) -> None:
        with self._changed:
            self._opened = True
            for waiting in (*self._waiting.values(), self._unmatched):
                while waiting:
                    self._release(waiting.pop(0))

    def hold_unmatched(self, bus: object, asker: str, on_dispatcher: bool) -> bool:
        """Hold a stand-in's "never asked in the recording" answer to `bus` until the feed
        ends (True: it goes) or `bus` is stopped first (False: its process died with the
        request, as the recorded one did)."""
        with self._changed:
            if self._opened:
                return True
            if any(b is bus for b in self._stopped):
                return False
            held = _Held(asker, on_dispatcher, bus=bus)
            self._unmatched.append(held)
            self._counts(held)[asker] += 1
            while not held.released:
                self._changed.wait()
            return not held.dropped

    def stopped(self, bus: object) -> int:
        """`bus` was closed: drop the unmatched answers held for it; how many."""
        with self._changed:
            self._stopped.append(bus)
            dropped = [h for h in self._unmatched if h.bus is bus]
            for held in dropped:
                self._unmatched.remove(held)
                held.dropped = True
                self._release(held)
            return len(dropped)

    def wait(self, identity: str, asker: str, on_dispatcher: bool) -> None:
        """Return when the reply to `identity` may go to `asker`."""
        with self._changed:
            if self._reached[identity] > 0:
                self._reached[identity] -= 1
                return
            if self._ahead[identity] <= 0 or self._opened:
                return
            held = _Held(asker, on_dispatcher)
            self._waiting[identity].append(held)
            self._counts(held)[asker] += 1
            while not held.released:
                self._changed.wait()

    def _release(self, held: _Held) -> None:
        held.released = True
        self._counts(held)[held.asker] -= 1
        self._changed.notify_all()

    def _counts(self, held: _Held) -> collections.Counter[str]:
        return self.held_on_dispatcher if held.on_dispatcher else self.held_in_background


class GatedBus(MemoryBus):
    """A rebuilt service's bus: its requests on `gated` topics (by path) get their replies
    through `gate`."""

    def __init__(
        self,
        network: MemoryNetwork,
        gate: ReplyGate,
        gated: dict[str, Any],
        answers: RecordedAnswers | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(network, **kwargs)
        self.gate = gate
        self.gated = gated  # path -> request type
        self.answers = answers  # the stand-ins' recorded replies
        self.forgiven = 0  # unmatched requests that died with this bus

    def request_raw(self, key: str, payload: bytes, timeout_s: float) -> tuple[bool, bytes] | None:
        answer = super().request_raw(key, payload, timeout_s)
        topic = topic_for_key(key)
        caller = threading.current_thread()
        if answer is None or topic is None or caller is threading.main_thread():
            return answer  # (the main thread is the feeder itself, building a service)
        if self.answers is not None and self.answers.unmatched(payload):
            on_dispatcher = _on_dispatcher(self, caller)
            if not self.gate.hold_unmatched(self, self.service, on_dispatcher):
                self.answers.forgive(topic.path, payload)
                gone = ErrorReply(
                    code=ErrorCode.INVALID, detail="the asking process ended", key=key
                )
                return False, encode(gone)  # not transient: nothing asks again
            return answer
        if topic.path not in self.gated:
            return answer
        identity = request_identity(topic.path, _json_or_none(payload), b"", self.gated[topic.path])
        self.gate.wait(identity, self.service, on_dispatcher=_on_dispatcher(self, caller))
        return answer


def _json_or_none(payload: bytes) -> object:
    try:
        return msgspec.json.decode(payload)
    except msgspec.DecodeError:
        return None


def _on_dispatcher(bus: MemoryBus, thread: threading.Thread) -> bool:
    # The dispatcher's worker thread is named after its bus (`Dispatcher.__init__`).
    return thread.name == f"dispatch-{bus.service or 'bus'}"


def settled(buses: Iterable[MemoryBus], gate: ReplyGate) -> bool:
    """Whether no bus can progress without the feed: each is idle, or its handler waits for
    a held reply, or all it has pending are held background requests."""
    for bus in buses:
        if not bus.dispatcher.busy:
            continue
        if gate.held_on_dispatcher[bus.service] > 0:
            continue
        held = gate.held_in_background[bus.service]
        # Each background request holds its dispatcher once (`Dispatcher.hold`); the count
        # is read from the dispatcher because the runtime has no public accessor for it.
        if held == 0 or bus.dispatcher._pending != held:
            return False
    return True
