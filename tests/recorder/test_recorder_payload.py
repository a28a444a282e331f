"""Payload kinds and stamps: the cheap decode must agree with a full parse."""

from __future__ import annotations

import json

import pytest

from services.recorder.payload import PayloadInfo, PayloadKind, Stamper, inspect_payload
from tests.support.garbage import garbage_payloads

JSON, RAW = PayloadKind.JSON, PayloadKind.RAW


@pytest.mark.parametrize(
    ("payload", "expected"),
    [
        (b'{"stamp_ns": 5, "step": 1}', PayloadInfo(JSON, 5)),
        (b'{"step": 1}', PayloadInfo(JSON, None)),  # no stamp
        (b'{"stamp_ns": 0}', PayloadInfo(JSON, None)),  # the wire default: unstamped
        (b'{"stamp_ns": -3}', PayloadInfo(JSON, None)),
        (b'{"stamp_ns": 18446744073709551616}', PayloadInfo(JSON, None)),  # 2**64
        (b'{"stamp_ns": "soon"}', PayloadInfo(JSON, None)),
        (b'{"stamp_ns": 1.5}', PayloadInfo(JSON, None)),
        (b"[1, 2]", PayloadInfo(RAW, None)),  # JSON, but not an object
        (b"42", PayloadInfo(RAW, None)),
        (b'[1, "unterminated', PayloadInfo(RAW, None)),
        (b'{"stamp_ns": 5} trailing', PayloadInfo(RAW, None)),
        (b"\xff\x00", PayloadInfo(RAW, None)),
        (b"", PayloadInfo(RAW, None)),
    ],
)
def test_inspect_payload(payload: bytes, expected: PayloadInfo) -> None:
    assert inspect_payload(payload) == expected


def _reference(payload: bytes) -> PayloadInfo:
    """The same rules by a full parse with the standard library."""
    try:
        value = json.loads(payload)
    except ValueError:
        return PayloadInfo(RAW, None)
    if not isinstance(value, dict):
        return PayloadInfo(RAW, None)
    stamp = value.get("stamp_ns")
    usable = type(stamp) is int and 0 < stamp < 2**64
    return PayloadInfo(JSON, stamp if usable else None)


def test_garbage_is_classified_as_a_full_parse_would() -> None:
    payloads = [*garbage_payloads(900, seed=3), b'{"stamp_ns": 7, "x": {"y": [1]}}']
    for payload in payloads:
        assert inspect_payload(payload) == _reference(payload), payload


def test_unstamped_payloads_take_the_last_stamp_seen() -> None:
    stamper = Stamper()
    times = [
        stamper.log_time_ns(info)
        for info in [
            PayloadInfo(RAW, None),  # before any stamp: 0
            PayloadInfo(JSON, 20),
            PayloadInfo(JSON, None),
            PayloadInfo(JSON, 10),  # earlier stamps are kept as they are
            PayloadInfo(RAW, None),
        ]
    ]
    assert times == [0, 20, 20, 10, 10]
