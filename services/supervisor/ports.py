"""Which port a new stack's router listens on.

Rules:
- `--port N` given: N, unless a stack holds it (refused, naming that stack's run id and
  supervisor pid) or another program listens there (refused, saying so).
- No port given: the default port if it is free, else a free port the kernel picks (so
  a second checkout's `refplan up` runs beside the first without flags); the CLI finds
  it through the run-info file.
"""

from __future__ import annotations

import socket

from services.runtime import stackinfo
from services.runtime.config import DEFAULT_PORT, check_port


class PortTaken(RuntimeError):
    """The port asked for is held; the message names it and its holder."""


def listening(port: int, host: str = "127.0.0.1") -> bool:
    """Whether something listens on `host:port` now (a bind test, so a port in TIME_WAIT
    after a stopped router counts as free, as it does for Zenoh)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError:
            return True
        return False


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def holder(port: int) -> str | None:
    """Who holds `port`, in words; None if it is free."""
    claim = stackinfo.claim_of(port)
    if claim is not None:
        return (
            f"the stack of run {claim.run_id} (supervisor pid {claim.supervisor_pid}, "
            f"checkout {claim.checkout})"
        )
    if listening(port):
        return "another program (not a refplan stack of this user)"
    return None


def choose_port(requested: int | None) -> tuple[int, str]:
    """The port to listen on, and a note for the user when it is not the one expected.
    Raises PortTaken for a requested port that is held."""
    if requested is not None:
        check_port(requested)
        held_by = holder(requested)
        if held_by is not None:
            raise PortTaken(f"port {requested} is held by {held_by}")
        return requested, ""
    held_by = holder(DEFAULT_PORT)
    if held_by is None:
        return DEFAULT_PORT, ""
    port = free_port()
    return port, f"default port {DEFAULT_PORT} is held by {held_by}; using port {port}"
