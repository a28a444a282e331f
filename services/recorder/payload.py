"""What a recorded payload is, and which sim time it carries, read as cheaply as possible.

Rules:
- A payload that is a JSON object is `PayloadKind.JSON`; anything else (other JSON values,
  bytes that are not JSON at all) is `PayloadKind.RAW` and is recorded as it came.
- A JSON object's stamp is its integer `stamp_ns` field, decoded without decoding the rest
  of the message. A stamp of 0 (the wire default, left by senders that do not know sim time,
  such as log records), a missing, non-integer or out-of-range stamp, and every RAW payload
  count as *unstamped*: `Stamper` gives them the last stamp it saw, so they sit in the
  timeline where they arrived.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import msgspec

MAX_STAMP_NS = 2**64 - 1  # MCAP times are unsigned 64-bit nanoseconds


class PayloadKind(enum.Enum):
    JSON = "json"
    RAW = "raw"


class _Stamped(msgspec.Struct):
    """Only the field the recorder needs; every other field is skipped, not decoded."""

    stamp_ns: int = 0


_stamp_decoder = msgspec.json.Decoder(_Stamped)
_any_decoder = msgspec.json.Decoder()


@dataclass(frozen=True, slots=True)
class PayloadInfo:
    kind: PayloadKind
    stamp_ns: int | None  # None: unstamped


def inspect_payload(payload: bytes) -> PayloadInfo:
    """The kind of `payload` and its own stamp, if it has a usable one."""
    try:
        stamp_ns = _stamp_decoder.decode(payload).stamp_ns
    except msgspec.ValidationError:
        # Valid JSON of the wrong shape, or an early type error in bytes that only start
        # like JSON: a full parse tells which (rare, so its cost does not matter).
        return PayloadInfo(_kind_of_unusual(payload), None)
    except msgspec.DecodeError:
        return PayloadInfo(PayloadKind.RAW, None)
    usable = 0 < stamp_ns <= MAX_STAMP_NS
    return PayloadInfo(PayloadKind.JSON, stamp_ns if usable else None)


def _kind_of_unusual(payload: bytes) -> PayloadKind:
    try:
        value = _any_decoder.decode(payload)
    except msgspec.DecodeError:
        return PayloadKind.RAW
    return PayloadKind.JSON if isinstance(value, dict) else PayloadKind.RAW


class Stamper:
    """Log times of a stream of payloads: their own stamp, else the last stamp seen (0 at
    first). Never reads a clock."""

    def __init__(self, last_stamp_ns: int = 0) -> None:
        self.last_stamp_ns = last_stamp_ns

    def log_time_ns(self, info: PayloadInfo) -> int:
        if info.stamp_ns is not None:
            self.last_stamp_ns = info.stamp_ns
        return self.last_stamp_ns
