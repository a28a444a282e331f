"""Zenoh session configuration (loopback, no multicast) and typed service configs.

Defaults of Zenoh listen on every interface and scout by multicast; a refplan system
talks over explicit TCP endpoints only, on 127.0.0.1 unless a deployment says otherwise.
"""

from __future__ import annotations

import json
import os
import re
import tomllib
import typing
from pathlib import Path
from typing import Any, TypeVar

import msgspec
import msgspec.inspect as mi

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
    """Load a TOML file into a config type whose Structs all set `forbid_unknown_fields`
    (checked: a config that would accept a misspelled key is a bug). Errors name the
    file, the key (as a path, `$.disturbances[0].when`) and the bad value."""
    _require_closed(config_type)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError(f"{path}: cannot read: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: {error}") from None
    if typing.get_origin(config_type) is dict:
        # A file of named tables: convert table by table, so errors name the table
        # (msgspec's own paths say `$[...]` for dict keys).
        _, table_type = typing.get_args(config_type)
        return typing.cast(
            T, {name: _convert(path, raw[name], table_type, f"$.{name}") for name in raw}
        )
    loaded: T = _convert(path, raw, config_type, "$")
    return loaded


def _convert(path: Path, raw: Any, config_type: Any, where: str) -> Any:
    try:
        return msgspec.convert(raw, config_type, str_keys=True)
    except msgspec.ValidationError as error:
        message = str(error).replace("`$", f"`{where}", 1) if where != "$" else str(error)
        if " - at `" not in message:
            message += f" - at `{where}`"
        raise ConfigError(f"{path}: {message}{_quoted_value(raw, str(error))}") from None


def _quoted_value(raw: Any, message: str) -> str:
    """`, got <value>` for the value at the `$...` path a msgspec error names, if any."""
    _, _, where = message.rpartition(" - at `")
    if not where.startswith("$"):
        return ""
    value = raw
    for step in re.findall(r"\.([^.\[`]+)|\[(\d+)\]", where.rstrip("`")):
        name, index = step
        try:
            value = value[int(index)] if index else value[name]
        except (KeyError, IndexError, TypeError):
            return ""
    text = repr(value)
    return f", got {text[:120]}{'...' if len(text) > 120 else ''}"


_CLOSED: set[Any] = set()  # config types already checked


def _require_closed(config_type: Any) -> None:
    if config_type in _CLOSED:
        return

    def visit(info: mi.Type, seen: set[type]) -> None:
        match info:
            case mi.StructType(cls=cls) if cls not in seen:
                seen.add(cls)
                if not info.forbid_unknown_fields:
                    raise TypeError(f"config type {cls.__qualname__} must forbid unknown fields")
                for field in info.fields:
                    visit(field.type, seen)
            case mi.UnionType(types=types):
                for member in types:
                    visit(member, seen)
            case (
                mi.ListType(item_type=t)
                | mi.SetType(item_type=t)
                | mi.FrozenSetType(item_type=t)
                | mi.VarTupleType(item_type=t)
            ):
                visit(t, seen)
            case mi.TupleType(item_types=types):
                for member in types:
                    visit(member, seen)
            case mi.DictType(value_type=t):
                visit(t, seen)
            case mi.Metadata(type=t):
                visit(t, seen)

    visit(mi.type_info(config_type), set())
    _CLOSED.add(config_type)
