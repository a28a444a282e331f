"""The bus contract, run against the in-memory bus and real Zenoh alike."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import pytest

from schemas.base import Kind, Topic
from schemas.clock import Clock
from schemas.errors import ErrorCode
from schemas.rpc import RPC_EXCHANGE, Exchange
from schemas.world import KB_QUERY, StateQuery, WorldState
from services.runtime.bus import Bus, RequestError, ServiceError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.support.net import client_bus
from tests.support.waiting import wait_for

TICKS = Topic("test/ticks", Clock)
ECHO = Topic("test/echo", Clock, kind=Kind.QUERYABLE, reply=Clock)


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


def serve_echo(bus: Bus) -> None:
    def echo(request: Clock, key: str) -> Clock:
        if request.step < 0:
            raise ServiceError(ErrorCode.INVALID, f"step must be >= 0, got {request.step}")
        if request.step == 13:
            raise RuntimeError("unlucky")
        return Clock(step=request.step + 1, dt_ns=request.dt_ns)

    bus.serve(ECHO, echo)


def wait_until_served(client: Bus) -> None:
    """Zenoh propagates declarations asynchronously: wait until a request gets through."""

    def answered() -> bool:
        try:
            client.request(ECHO, Clock(step=0, dt_ns=0), timeout_s=0.5)
        except RequestError as error:
            return error.code not in (ErrorCode.TIMEOUT, ErrorCode.UNAVAILABLE)
        return True

    wait_for(answered, 5, "the echo queryable to be reachable")


def test_publish_reaches_subscriber_in_order(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    received: list[int] = []
    done = threading.Event()

    def on_tick(message: Clock, key: str) -> None:
        received.append(message.step)
        if message.step == 99:
            done.set()

    service.subscribe(TICKS, on_tick)
    serve_echo(service)
    wait_until_served(client)
    for step in range(100):
        client.publish(TICKS, Clock(step=step, dt_ns=1))
    assert done.wait(5)
    assert received == list(range(100))


def test_request_reply_and_typed_errors(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    serve_echo(service)
    wait_until_served(client)
    assert client.request(ECHO, Clock(step=4, dt_ns=2)) == Clock(step=5, dt_ns=2)
    with pytest.raises(RequestError) as invalid:
        client.request(ECHO, Clock(step=-1, dt_ns=0))
    assert invalid.value.code == ErrorCode.INVALID
    assert "got -1" in invalid.value.reply.detail
    with pytest.raises(RequestError) as internal:
        client.request(ECHO, Clock(step=13, dt_ns=0))
    assert internal.value.code == ErrorCode.INTERNAL
    assert "unlucky" in internal.value.reply.detail
    assert client.request(ECHO, Clock(step=1, dt_ns=0)).step == 2, "still serving after a bug"


def test_malformed_payloads_are_counted_answered_and_survived(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    good: list[Clock] = []
    service.subscribe(TICKS, lambda message, key: good.append(message))
    serve_echo(service)
    wait_until_served(client)
    ticks, echo = client.key(TICKS), client.key(ECHO)
    garbage = [b"\xff\xfe", b"{", b"[]", b'{"step": "one", "dt_ns": 1}', b'{"dt_ns": 1}', b"null"]
    for payload in garbage:
        client.put_raw(ticks, payload)
        ok, reply = client.request_raw(echo, payload, 2.0) or (True, b"")
        assert not ok and b'"malformed"' in reply
    client.publish(TICKS, Clock(step=1, dt_ns=1))
    wait_for(lambda: good, 5, "the good message after the garbage")
    assert service.malformed[ticks] == len(garbage)
    assert service.malformed[echo] == len(garbage)


def test_request_without_queryable_is_unavailable_at_once(pair: tuple[Bus, Bus]) -> None:
    _, client = pair
    with pytest.raises(RequestError) as error:
        client.request(KB_QUERY, StateQuery(), timeout_s=5)
    assert error.value.code == ErrorCode.UNAVAILABLE


def test_undecodable_reply_is_a_typed_error(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    service.serve_raw(service.key(KB_QUERY), lambda key, payload: (True, b"not a state"))
    with pytest.raises(RequestError) as error:
        wait_for(lambda: _reply_of(client), 5, "a reply")
    assert error.value.code == ErrorCode.MALFORMED


def _reply_of(client: Bus) -> WorldState | None:
    try:
        return client.request(KB_QUERY, StateQuery(), timeout_s=0.5)
    except RequestError as error:
        if error.code in (ErrorCode.TIMEOUT, ErrorCode.UNAVAILABLE):
            return None
        raise


def test_liveliness_tokens_are_seen_appear_and_vanish(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    seen: list[tuple[str, bool]] = []
    token = service.declare_token("refplan/default/health/svc")
    client.watch_tokens("refplan/default/health/*", lambda key, alive: seen.append((key, alive)))
    wait_for(lambda: ("refplan/default/health/svc", True) in seen, 5, "the token")
    token.undeclare()
    wait_for(lambda: ("refplan/default/health/svc", False) in seen, 5, "the token to vanish")


def test_every_answered_request_is_mirrored_for_the_recording(pair: tuple[Bus, Bus]) -> None:
    service, client = pair
    exchanges: list[Exchange] = []
    client.subscribe(RPC_EXCHANGE, lambda exchange, key: exchanges.append(exchange), "svc")
    serve_echo(service)
    wait_until_served(client)
    client.request(ECHO, Clock(step=4, dt_ns=2, stamp_ns=40))
    client.request_raw(client.key(ECHO), b"\xffgarbage", 2.0)
    wait_for(lambda: len(exchanges) >= 3, 5, "the mirrored exchanges")
    good, bad = exchanges[-2:]
    assert good.ok and good.stamp_ns == 40 and good.key == client.key(ECHO)
    assert good.request["step"] == 4 and good.reply["step"] == 5
    assert not bad.ok and bad.request is None and bad.request_bytes == b"\xffgarbage"
    assert bad.reply["code"] == "malformed"
