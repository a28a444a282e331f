"""Zenoh session configuration (loopback, no multicast) and typed service configs.

Defaults of Zenoh listen on every interface and scout by multicast; a refplan system
talks over explicit TCP endpoints only, on 127.0.0.1 unless a deployment says otherwise.
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any, TypeVar

import msgspec

T = TypeVar("T")

ROUTER_ENV = "REFPLAN_ROUTER"  # e.g. tcp/127.0.0.1:7447: where services connect
NAMESPACE_ENV = "REFPLAN_NAMESPACE"
DEFAULT_PORT = 7447


class ConfigError(ValueError):
    """A configuration file or value is invalid; the message names file, key and value."""


def endpoint(port: int, host: str = "127.0.0.1") -> str:
    return f"tcp/{host}:{port}"


def zenoh_config_json(
    *,
    mode: str,
    connect: list[str] | None = None,
    listen: list[str] | None = None,
    connect_timeout_ms: int = -1,
) -> str:
    """JSON5 text of a Zenoh config: explicit endpoints, multicast scouting off.

    A client waits `connect_timeout_ms` for its router (-1: forever, which suits a service
    started before its router is up; a CLI should give up and say so)."""
    if mode not in ("router", "peer", "client"):
        raise ConfigError(f"zenoh mode must be router, peer or client, got {mode!r}")
    config: dict[str, Any] = {
        "mode": mode,
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "connect": {"endpoints": connect or []},
        "listen": {"endpoints": listen or []},
    }
    if mode == "client":
        config["connect"]["timeout_ms"] = connect_timeout_ms
    return json.dumps(config)


def client_config_json(router: str | None = None) -> str:
    """The config of a service: a client of the router in $REFPLAN_ROUTER (or the default)."""
    router = router or os.environ.get(ROUTER_ENV) or endpoint(DEFAULT_PORT)
    return zenoh_config_json(mode="client", connect=[router])


def namespace() -> str:
    return os.environ.get(NAMESPACE_ENV, "default")


def load_toml(path: Path, config_type: type[T]) -> T:
    """Load a TOML file into a config Struct (which should set `forbid_unknown_fields`)."""
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: {error}") from None
    try:
        return msgspec.convert(raw, config_type, str_keys=True)
    except msgspec.ValidationError as error:
        raise ConfigError(f"{path}: {error}") from None
