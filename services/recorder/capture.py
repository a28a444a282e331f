"""Every sample of the system, with the history its publishers still hold, and where each
came from.

Publishers keep a cache of their last samples per key (`ZenohBus.put_raw`, Zenoh's
advanced publishers). The recorder subscribes with history: on declaring, it fetches
those caches, so the samples published while no recorder ran (the old one killed, the
new one not yet subscribed) and the ones the old one had not yet put on disk reach the new
one. Each sample carries its origin (publisher entity and its sequence number), so a
sample that the old part already holds is recognised as the same one when the parts are
read back as one recording.

A bus that is not Zenoh (the in-memory bus of tests) has no history: samples come without
origin.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from services.runtime.bus import Bus, Declaration

HISTORY_SAMPLES = 256  # per publisher: as many as `ZenohBus` caches
SOURCE_METADATA_KEY = "refplan.source"  # MCAP channel metadata: the publishing entity


@dataclass(frozen=True, slots=True)
class Origin:
    """Who published a sample: `source` names the publishing entity (Zenoh id and entity
    id), `sequence` counts its samples; `published_ns` is its Zenoh timestamp (the
    publisher session's hybrid logical clock, ns since the epoch; 0 when it has none)."""

    source: str
    sequence: int
    published_ns: int = 0


OriginCallback = Callable[[str, bytes, "Origin | None"], None]


class _Undeclare(Declaration):
    def __init__(self, entity: object) -> None:
        self._entity: object | None = entity

    def undeclare(self) -> None:
        entity, self._entity = self._entity, None
        if entity is not None:
            entity.undeclare()  # type: ignore[attr-defined]


def capture(bus: Bus, pattern: str, callback: OriginCallback) -> Declaration:
    """Deliver `callback(key, payload, origin)` on the bus's dispatcher for every sample
    matching `pattern`, the publishers' history first. Undeclare before the bus closes."""
    from services.runtime.zenoh_bus import ZenohBus  # zenoh only where it is used

    if not isinstance(bus, ZenohBus):
        return bus.subscribe_raw(pattern, lambda key, payload: callback(key, payload, None))

    import zenoh
    import zenoh.ext

    submit = bus.dispatcher.submit

    def on_sample(sample: zenoh.Sample) -> None:
        key, payload = str(sample.key_expr), sample.payload.to_bytes()
        info = sample.source_info
        origin = None
        if info is not None:
            source = f"{info.source_id.zid}:{info.source_id.eid}"
            published_ns = _ntp64_ns(str(sample.timestamp)) if sample.timestamp else 0
            origin = Origin(source=source, sequence=info.source_sn, published_ns=published_ns)
        submit(lambda: callback(key, payload, origin))

    subscriber = zenoh.ext.declare_advanced_subscriber(
        bus.session,
        pattern,
        on_sample,
        history=zenoh.ext.HistoryConfig(max_samples=HISTORY_SAMPLES),
    )
    return _Undeclare(subscriber)


def _ntp64_ns(timestamp: str) -> int:
    """Nanoseconds of a Zenoh timestamp's lossless form `<NTP64>/<id>` (32 bits of seconds,
    32 of fraction)."""
    ntp64 = int(timestamp.split("/", 1)[0])
    return (ntp64 >> 32) * 1_000_000_000 + (((ntp64 & 0xFFFFFFFF) * 1_000_000_000) >> 32)
