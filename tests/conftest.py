"""Fixtures shared by all tests: a Zenoh router on a free loopback port."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from hypothesis import HealthCheck, settings

from services.runtime.config import ROUTER_ENV, endpoint, zenoh_config_json
from services.runtime.zenoh_bus import ZenohBus
from tests.support.net import free_port

# Properties are checked by their examples, not timed: on a loaded 2-core machine the
# generation and the examples run slower, which is no failure of the code under test.
settings.register_profile("refplan", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("refplan")


@pytest.fixture
def router() -> Iterator[ZenohBus]:
    """A router session listening on 127.0.0.1:<free port>; `router.endpoint` says where."""
    port = free_port()
    bus = ZenohBus(zenoh_config_json(mode="router", listen=[endpoint(port)]), service="router")
    bus.endpoint = endpoint(port)  # type: ignore[attr-defined]
    try:
        yield bus
    finally:
        bus.close()


@pytest.fixture
def service_env(router: ZenohBus) -> dict[str, str]:
    """Environment for service processes that connect to the test router."""
    return {**os.environ, ROUTER_ENV: router.endpoint}  # type: ignore[attr-defined]
