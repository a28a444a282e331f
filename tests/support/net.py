"""Hermetic networking for tests: free loopback ports and routers on them."""

from __future__ import annotations

import socket


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def client_bus(router_endpoint: str, service: str = "test-client"):
    """A ZenohBus client of the router at `router_endpoint` (gives up after 5 s)."""
    from services.runtime.config import zenoh_config_json
    from services.runtime.zenoh_bus import ZenohBus

    config = zenoh_config_json(mode="client", connect=[router_endpoint], connect_timeout_ms=5000)
    return ZenohBus(config, service=service)
