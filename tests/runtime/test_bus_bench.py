"""`refplan bench bus` on tiny sizes: both routers measured, every message delivered."""

from __future__ import annotations

import pytest

from services.bench import bus_bench

pytestmark = pytest.mark.integration


def test_the_bus_benchmark_measures_the_open_and_the_secured_router() -> None:
    figures = bus_bench.run(round_trips=20, messages=300, rounds=1)
    for name in ("open", "secured"):
        assert figures[name]["delivered"] == 300, figures
        assert 0 < figures[name]["round_trip_p50_us"] <= figures[name]["round_trip_p95_us"]
        assert figures[name]["messages_per_s"] > 0
    assert set(figures["cost"]) == {
        "round_trip_p50_us",
        "round_trip_p95_us",
        "throughput_change_pct",
    }
