"""The cost of the authenticated, authorised bus: the same traffic over an open router
and over one configured as `refplan up` configures it (user/password authentication and
the stack's access-control rules).

For each router: a kb-like server (logged in as `kb`) answers `kb/query` with a small
WorldState through the typed bus (its rpc mirror included, as in a run), and a client
(logged in as `cli`) measures request/reply round trips (after a warm-up); then the
server publishes `kb/delta` messages as fast as it can and the client counts them.
All sessions run in this process over loopback TCP, one router at a time. The two
routers take turns for `rounds` rounds (order alternating) and each figure is the median
over the rounds, so a burst of load on a shared machine moves both alike; the load
average at the start is reported with them.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import msgspec

from schemas.world import (
    KB_DELTA,
    KB_QUERY,
    DeltaCause,
    Fact,
    StateQuery,
    WorldDelta,
    WorldState,
)
from services.bench.stats import percentile
from services.runtime import credentials
from services.runtime.config import endpoint, zenoh_config_json
from services.runtime.credentials import Credentials
from services.runtime.zenoh_bus import ZenohBus
from services.supervisor.access import access_control
from services.supervisor.ports import free_port

DEFAULT_ROUND_TRIPS = 1000
DEFAULT_MESSAGES = 10_000
DEFAULT_ROUNDS = 5
WARM_UP = 200
DELIVERY_TIMEOUT_S = 30.0
STATE = WorldState(
    revision=1,
    domain="household",
    problem="fetch-cup",
    objects={"cup1": "cup", "omnirob": "robot"},
    facts=(Fact(predicate="position", args=("cup1", "shelf-left")),),
)
DELTA = WorldDelta(
    revision=2,
    added=(Fact(predicate="position", args=("cup1", "dining-table")),),
    cause=DeltaCause.UPDATE,
)


def run(
    round_trips: int = DEFAULT_ROUND_TRIPS,
    messages: int = DEFAULT_MESSAGES,
    rounds: int = DEFAULT_ROUNDS,
    progress: Callable[[str], None] = lambda line: None,
) -> dict[str, Any]:
    """Figures for the open and the secured router (medians over `rounds`), and what
    security costs."""
    figures: dict[str, Any] = {
        "round_trips": round_trips,
        "messages": messages,
        "rounds": rounds,
        "load_average_1min": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
    }
    per_round: dict[str, list[dict[str, Any]]] = {"open": [], "secured": []}
    for number in range(rounds):
        order = ("open", "secured") if number % 2 == 0 else ("secured", "open")
        for name in order:
            progress(f"round {number + 1}/{rounds}, {name} router")
            per_round[name].append(_measure(name == "secured", round_trips, messages))
    for name, measured in per_round.items():
        figures[name] = {key: statistics.median(m[key] for m in measured) for key in measured[0]}
    open_, secured_ = figures["open"], figures["secured"]
    figures["cost"] = {
        "round_trip_p50_us": round(secured_["round_trip_p50_us"] - open_["round_trip_p50_us"], 1),
        "round_trip_p95_us": round(secured_["round_trip_p95_us"] - open_["round_trip_p95_us"], 1),
        "throughput_change_pct": round(
            100 * (secured_["messages_per_s"] / open_["messages_per_s"] - 1), 1
        ),
    }
    return figures


def _measure(secured: bool, round_trips: int, messages: int) -> dict[str, Any]:
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="refplan-bench-bus-") as folder:
        logins: dict[str, Credentials | None] = {"kb": None, "cli": None}
        router_auth: dict[str, Any] | None = None
        rules: dict[str, Any] | None = None
        if secured:
            run_dir = Path(folder)
            files = credentials.generate(run_dir, logins)
            logins = {user: credentials.load(path) for user, path in files.items()}
            router_auth = {
                "auth": {"usrpwd": {"dictionary_file": str(credentials.dictionary_file(run_dir))}}
            }
            rules = access_control("default", list(logins))
        router = ZenohBus(
            zenoh_config_json(
                mode="router", listen=[endpoint(port)], auth=router_auth, access_control=rules
            ),
            service="bench-router",
        )
        with (
            router,
            _client(port, logins["kb"], "kb") as server,
            _client(port, logins["cli"], "bench") as client,
        ):
            server.serve(KB_QUERY, lambda _query, _key: STATE)
            _wait_served(client)
            samples = _round_trips(client, WARM_UP + round_trips)[WARM_UP:]
            delivered, elapsed_s = _publish(server, client, messages)
    return {
        "round_trip_p50_us": round(1e6 * (percentile(samples, 50) or 0.0), 1),
        "round_trip_p95_us": round(1e6 * (percentile(samples, 95) or 0.0), 1),
        "delivered": delivered,
        "messages_per_s": round(delivered / elapsed_s),
    }


def _client(port: int, login: Credentials | None, service: str) -> ZenohBus:
    config = zenoh_config_json(
        mode="client",
        connect=[endpoint(port)],
        connect_timeout_ms=5000,
        auth=login.zenoh_auth() if login else None,
    )
    return ZenohBus(config, service=service)


def _wait_served(client: ZenohBus) -> None:
    deadline = time.monotonic() + 10
    while True:
        try:
            client.request(KB_QUERY, StateQuery(), timeout_s=1)
            return
        except Exception:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def _round_trips(client: ZenohBus, count: int) -> list[float]:
    samples = []
    for _ in range(count):
        started = time.perf_counter()
        client.request(KB_QUERY, StateQuery(), timeout_s=5)
        samples.append(time.perf_counter() - started)
    return samples


def _publish(server: ZenohBus, client: ZenohBus, messages: int) -> tuple[int, float]:
    """Publish `messages` deltas; (how many arrived, seconds from the first put to the
    last arrival, or to the delivery timeout)."""
    received = 0
    last_arrival = 0.0
    routed, done = threading.Event(), threading.Event()

    def on_delta(delta: WorldDelta, _key: str) -> None:
        nonlocal received, last_arrival
        if delta.revision != DELTA.revision:  # a probe: the subscription is routed
            routed.set()
            return
        received += 1
        last_arrival = time.perf_counter()
        if received == messages:
            done.set()

    client.subscribe(KB_DELTA, on_delta)
    probe = msgspec.structs.replace(DELTA, revision=DELTA.revision - 1)
    while not routed.wait(0.05):
        server.publish(KB_DELTA, probe)
    started = time.perf_counter()
    for _ in range(messages):
        server.publish(KB_DELTA, DELTA)
    done.wait(DELIVERY_TIMEOUT_S)
    return received, max(last_arrival - started, 1e-9)
