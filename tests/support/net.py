"""Hermetic networking for tests: free loopback ports and routers on them."""

from __future__ import annotations

import socket
from pathlib import Path


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def client_bus(router_endpoint: str, service: str = "test-client", user: str | None = None):
    """A ZenohBus client of the router at `router_endpoint` (gives up after 5 s).

    When a stack started by `refplan up` holds that port, the client logs in with that
    run's credentials (from its run folder): as the command line, or as `user` (a service
    of the stack, for a test that poses as one) and takes the stack's namespace."""
    from services.runtime import credentials, stackinfo
    from services.runtime.config import zenoh_config_json
    from services.runtime.zenoh_bus import ZenohBus

    auth, namespace = None, "default"
    claim = stackinfo.claim_of(int(router_endpoint.rsplit(":", 1)[-1]))
    if claim is not None:
        login_file = credentials.credentials_file(Path(claim.run_dir), user or credentials.CLI_USER)
        auth, namespace = credentials.load(login_file).zenoh_auth(), claim.namespace
    elif user is not None:
        raise AssertionError(f"no stack holds {router_endpoint}: cannot log in as {user!r}")
    config = zenoh_config_json(
        mode="client", connect=[router_endpoint], connect_timeout_ms=5000, auth=auth
    )
    return ZenohBus(config, namespace=namespace, service=service)
