"""Garbage payloads for robustness tests: random bytes, wrong types, wrong fields."""

from __future__ import annotations

import json
import random


def garbage_payloads(count: int, seed: int) -> list[bytes]:
    """`count` payloads cycling through the three kinds of garbage, reproducible by seed."""
    rng = random.Random(seed)
    wrong_types = [b"null", b"42", b'"text"', b"[1, 2, 3]", b"true", b"{}"]
    payloads: list[bytes] = []
    for i in range(count):
        match i % 3:
            case 0:
                payloads.append(rng.randbytes(rng.randint(0, 64)))
            case 1:
                payloads.append(rng.choice(wrong_types))
            case _:
                fields = {
                    f"f{rng.randint(0, 9)}": rng.choice([1, "x", None, [], {}])
                    for _ in range(rng.randint(1, 4))
                }
                fields[rng.choice(["step", "stamp_ns", "revision", "goal"])] = rng.choice(
                    ["not-a-number", -1.5, [None], {"x": 1}]
                )
                payloads.append(json.dumps(fields).encode())
    return payloads
