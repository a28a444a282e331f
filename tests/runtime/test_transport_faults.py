"""Transport faults, on the in-memory bus and real Zenoh alike: a silent server is a
timeout (and retrying gets through once it answers again), absurdly nested JSON gets a
`malformed` reply, and no error reply echoes an unbounded input."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import pytest

from schemas.base import Kind, Topic
from schemas.clock import Clock
from schemas.errors import ErrorCode
from schemas.rpc import RPC_EXCHANGE, Exchange
from services.runtime.bus import MAX_DETAIL_CHARS, Bus, RequestError, ServiceError, quote
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.support.net import client_bus
from tests.support.waiting import wait_for

ECHO = Topic("test/echo", Clock, kind=Kind.QUERYABLE, reply=Clock)
HUGE = 10_000_000


@pytest.fixture(params=["memory", "zenoh"])
def pair(request: pytest.FixtureRequest) -> Iterator[tuple[Bus, Bus]]:
    """Two buses that can reach each other: (service, client)."""
    if request.param == "memory":
        network = MemoryNetwork()
        buses = (MemoryBus(network, service="svc"), MemoryBus(network, service="client"))
    else:
        router = request.getfixturevalue("router")
        buses = (client_bus(router.endpoint, "svc"), client_bus(router.endpoint, "client"))
    try:
        yield buses
    finally:
        for bus in buses:
            bus.close()


def serve_echo(bus: Bus, release: threading.Event | None = None) -> None:
    """Echo a Clock; step 7 waits for `release` first (a server that stalls); step -1
    is refused with the whole (huge) value in the detail, as a careless handler would."""

    def echo(request: Clock, key: str) -> Clock:
        if request.step == 7 and release is not None:
            release.wait(10)
        if request.step == -1:
            raise ServiceError(ErrorCode.INVALID, "unknown predicate " + "p" * HUGE)
        return Clock(step=request.step + 1, dt_ns=request.dt_ns)

    bus.serve(ECHO, echo)


def wait_until_served(client: Bus) -> None:
    def answered() -> bool:
        try:
            client.request(ECHO, Clock(step=0, dt_ns=0), timeout_s=0.5)
        except RequestError as error:
            return error.code not in (ErrorCode.TIMEOUT, ErrorCode.UNAVAILABLE)
        return True

    wait_for(answered, 5, "the echo queryable to be reachable")


def test_a_stalled_server_is_a_timeout_and_a_retry_gets_through(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    release = threading.Event()
    serve_echo(service, release)
    wait_until_served(client)
    with pytest.raises(RequestError) as stalled:
        client.request(ECHO, Clock(step=7, dt_ns=0), timeout_s=0.5)
    assert stalled.value.code is ErrorCode.TIMEOUT, stalled.value
    assert "0.5 s" in stalled.value.reply.detail
    # The server answers again once released: the retrying request gets through.
    threading.Timer(0.3, release.set).start()
    reply = client.request_until_served(ECHO, Clock(step=1, dt_ns=0), timeout_s=0.5, patience_s=10)
    assert reply.step == 2


def test_json_nested_a_thousand_deep_gets_a_malformed_reply(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    serve_echo(service)
    wait_until_served(client)
    deep = b'{"step": 1, "dt_ns": 0, "extra": ' + b"[" * 1000 + b"]" * 1000 + b"}"
    for payload in (deep, b"[" * 1000 + b"]" * 1000, b"[" * 100_000):
        answer = client.request_raw(client.key(ECHO), payload, 5.0)
        assert answer is not None, "every request gets a reply"
        ok, reply = answer
        assert not ok and b'"malformed"' in reply, reply[:200]
    assert client.request(ECHO, Clock(step=1, dt_ns=0)).step == 2, "still serving"


def test_error_replies_and_their_records_stay_small_for_huge_inputs(
    pair: tuple[Bus, Bus],
) -> None:
    service, client = pair
    exchanges: list[Exchange] = []
    client.subscribe(RPC_EXCHANGE, lambda exchange, key: exchanges.append(exchange), "svc")
    serve_echo(service)
    wait_until_served(client)
    with pytest.raises(RequestError) as refused:
        client.request(ECHO, Clock(step=-1, dt_ns=0), timeout_s=10)
    detail = refused.value.reply.detail
    assert refused.value.code is ErrorCode.INVALID
    assert len(detail) <= MAX_DETAIL_CHARS + 100, len(detail)
    assert detail.startswith("unknown predicate ppp") and f"{HUGE + 18:,} chars" in detail
    # A huge undecodable request: the reply is small, and so is its record.
    garbage = b'{"step": "' + b"x" * HUGE + b'"}'
    answer = client.request_raw(client.key(ECHO), garbage, 10.0)
    assert answer is not None and not answer[0] and len(answer[1]) < 2 * MAX_DETAIL_CHARS
    wait_for(lambda: any(not e.ok and e.request is None for e in exchanges), 10, "the records")
    record = next(e for e in exchanges if not e.ok and e.request is None)
    assert len(record.request_bytes) < 2 * MAX_DETAIL_CHARS
    assert record.reply["code"] == "malformed"


def test_quote_bounds_a_value_and_says_how_long_it_was() -> None:
    assert quote("cup1") == "'cup1'"
    long = quote("c" * 1000)
    assert long.startswith("'cccc") and long.endswith("... (1,000 chars)") and len(long) < 240
