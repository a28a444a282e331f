"""The supervisor's view of the services it runs, for `refplan status`."""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Kind, Message, Topic


class ServiceState(enum.Enum):
    STARTING = "starting"  # process started, liveliness token not seen yet
    READY = "ready"  # token seen and still alive
    UNHEALTHY = "unhealthy"  # process running but its token vanished
    BACKOFF = "backoff"  # exited unexpectedly; waiting to restart
    STOPPED = "stopped"
    FAILED = "failed"  # gave up: exited before ever getting ready too often


class ServiceStatus(msgspec.Struct, frozen=True, kw_only=True):
    name: str
    state: ServiceState
    pid: int = 0
    restarts: int = 0
    last_exit_code: int | None = None


class StatusQuery(Message, frozen=True, kw_only=True):
    pass


class SupervisorStatus(Message, frozen=True, kw_only=True):
    stack: str
    run_id: str
    pid: int
    services: tuple[ServiceStatus, ...]


SUPERVISOR_STATUS: Topic[StatusQuery, SupervisorStatus] = Topic(
    "supervisor/status",
    StatusQuery,
    kind=Kind.QUERYABLE,
    reply=SupervisorStatus,
    doc="health, pid and restarts of every service",
)
