"""Zenoh session configuration (loopback, no multicast) and typed service configs.

Defaults of Zenoh listen on every interface and scout by multicast; a refplan system
talks over explicit TCP endpoints only, on 127.0.0.1 unless a deployment says otherwise.
"""

from __future__ import annotations

import json
import os
import re
import tomllib
import types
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
    """A configuration file or value is invalid; the message names file, key and value.

    `ConfigError(file, detail, key)` keeps the file, the key (a path such as
    `$.disturbances[0].when`, empty for the whole file) and the detail apart, for callers
    that raise their own error kind; `ConfigError(message)` is a whole message."""

    def __init__(self, file: str, detail: str | None = None, key: str = "") -> None:
        super().__init__(file if detail is None else f"{file}: {detail}")
        self.file = "" if detail is None else file
        self.key = key
        self.detail = file if detail is None else detail


def endpoint(port: int, host: str = "127.0.0.1") -> str:
    return f"tcp/{host}:{port}"


_NAMESPACE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


def check_port(port: int) -> int:
    """`port` if it is a TCP port number (1-65535); ConfigError naming it otherwise."""
    if not 1 <= port <= 65535:
        raise ConfigError(f"port must be 1-65535, got {port}")
    return port


def check_namespace(name: str) -> str:
    """`name` if it is one key chunk of letters, digits, '-' and '_' (no '/', no Zenoh
    wildcard `*`, `$` or `**`: a namespace selects one system, never several)."""
    if not _NAMESPACE.fullmatch(name):
        raise ConfigError(
            f"namespace must be letters, digits, '-' or '_' (starting with a letter or digit), "
            f"got {name!r}"
        )
    return name


def zenoh_config_json(
    *,
    mode: str,
    connect: list[str] | None = None,
    listen: list[str] | None = None,
    connect_timeout_ms: int = -1,
    auth: dict[str, Any] | None = None,
    access_control: dict[str, Any] | None = None,
) -> str:
    """JSON5 text of a Zenoh config: explicit endpoints, multicast scouting off.

    A client waits `connect_timeout_ms` for its router (-1: forever, which suits a service
    started before its router is up; a CLI should give up and say so). `auth` is the
    `transport` fragment of Zenoh's authentication (a client's user and password, or a
    router's dictionary file); `access_control` the router's rules."""
    if mode not in ("router", "peer", "client"):
        raise ConfigError(f"zenoh mode must be router, peer or client, got {mode!r}")
    config: dict[str, Any] = {
        "mode": mode,
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "connect": {"endpoints": connect or []},
        "listen": {"endpoints": listen or []},
        # Every sample carries its publisher's hybrid logical clock: the recorder keeps it,
        # so samples a restarted recorder fetches from caches find their place in the run.
        "timestamping": {"enabled": True},
    }
    if mode == "client":
        config["connect"]["timeout_ms"] = connect_timeout_ms
    if auth is not None:
        config["transport"] = auth
    if access_control is not None:
        config["access_control"] = access_control
    return json.dumps(config)


def client_config_json(router: str | None = None) -> str:
    """The config of a service: a client of the router in $REFPLAN_ROUTER (or the default),
    logged in with the credentials in $REFPLAN_CREDENTIALS when set (ConfigError naming
    the file if they cannot be read)."""
    from services.runtime import credentials  # it imports ConfigError from here

    router = router or os.environ.get(ROUTER_ENV) or endpoint(DEFAULT_PORT)
    login = credentials.from_environment()
    return zenoh_config_json(
        mode="client", connect=[router], auth=login.zenoh_auth() if login else None
    )


def namespace() -> str:
    """The namespace of this service's system ($REFPLAN_NAMESPACE, checked)."""
    return check_namespace(os.environ.get(NAMESPACE_ENV, "default"))


def load_toml(path: Path, config_type: type[T]) -> T:
    """Load a TOML file into a config type whose Structs all set `forbid_unknown_fields`
    (checked: a config that would accept a misspelled key is a bug). Errors name the
    file, the key (as a path, `$.disturbances[0].when`) and the bad value."""
    _require_closed(config_type)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(str(path), "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError(str(path), f"cannot read: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(str(path), f"not valid TOML: {error}") from None
    return convert_config(raw, config_type, str(path))


def convert_config(raw: Any, config_type: type[T], source: str) -> T:
    """`raw` (a parsed TOML document from `source`) as `config_type`, checked like
    `load_toml` does."""
    _require_closed(config_type)
    if typing.get_origin(config_type) is dict:
        # A file of named tables: convert table by table, so errors name the table
        # (msgspec's own paths say `$[...]` for dict keys).
        if not isinstance(raw, dict):
            raise ConfigError(source, "expected a table of tables")
        _, table_type = typing.get_args(config_type)
        return typing.cast(
            T, {name: _convert(source, raw[name], table_type, f"$.{name}") for name in raw}
        )
    loaded: T = _convert(source, raw, config_type, "$")
    return loaded


def _convert(source: str, raw: Any, config_type: Any, where: str) -> Any:
    try:
        return msgspec.convert(raw, config_type, str_keys=True)
    except msgspec.ValidationError as error:
        reason, _, at = str(error).rpartition(" - at `")
        if not reason:
            reason, at = str(error), "$`"
        path = _name_dict_keys(raw, config_type, at.rstrip("`"))
        unknown = re.match(r"Object contains unknown field `([^`]+)`", reason)
        if unknown:
            path += f".{unknown.group(1)}"
        key = where + path[1:]
        detail = f"{reason} - at `{key}`{_quoted_value(raw, path)}"
        raise ConfigError(source, detail, key) from None


def _name_dict_keys(raw: Any, config_type: Any, path: str) -> str:
    """msgspec's error `path` with each `[...]` (a dict key it does not name) replaced by
    `.<key>` of the first entry there that fails to convert."""
    steps = re.findall(r"\.([^.\[]+)|\[(\d+|\.\.\.)\]", path.removeprefix("$"))
    named = "$"
    value, hint = raw, config_type
    for name, index in steps:
        hint = _unwrapped(hint, value)
        try:
            if index == "...":
                value_hint = typing.get_args(hint)[1]
                name = next(k for k, v in value.items() if not _converts(v, value_hint))
                value, hint = value[name], value_hint
                named += f".{name}"
            elif index:
                value, hint = value[int(index)], typing.get_args(hint)[0]
                named += f"[{index}]"
            else:
                value = value[name]
                hint = typing.get_type_hints(hint, include_extras=True)[name]
                named += f".{name}"
        except (KeyError, IndexError, TypeError, StopIteration, AttributeError):
            return path
    return named


def _unwrapped(hint: Any, value: Any) -> Any:
    """The container type a value of `hint` has: Annotated and unions peeled off."""
    while True:
        origin = typing.get_origin(hint)
        if origin is typing.Annotated:
            hint = typing.get_args(hint)[0]
        elif origin in (typing.Union, types.UnionType):
            members = [m for m in typing.get_args(hint) if m is not type(None)]
            fitting = [m for m in members if _converts(value, m)] or members
            hint = next(
                (m for m in fitting if isinstance(value, dict) == _is_mapping(m)), fitting[0]
            )
        else:
            return hint


def _is_mapping(hint: Any) -> bool:
    return typing.get_origin(hint) is dict or (
        isinstance(hint, type) and issubclass(hint, msgspec.Struct)
    )


def _converts(value: Any, hint: Any) -> bool:
    try:
        msgspec.convert(value, hint, str_keys=True)
    except msgspec.ValidationError:
        return False
    return True


def _quoted_value(raw: Any, path: str) -> str:
    """` (value: <value>)` for the value at `path` (`$.a.b[0]`), if there is one."""
    value = raw
    for name, index in re.findall(r"\.([^.\[]+)|\[(\d+)\]", path.removeprefix("$")):
        try:
            value = value[int(index)] if index else value[name]
        except (KeyError, IndexError, TypeError):
            return ""
    text = repr(value)
    return f" (value: {text[:120]}{'...' if len(text) > 120 else ''})"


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


def dump_toml(document: dict[str, Any]) -> str:
    """TOML text of a document of scalars, tables and arrays of tables (nested tables
    inline), as `tomllib` reads back to the same document: for tools that write a config
    derived from a shipped one."""
    lines: list[str] = []
    tables: list[str] = []
    for key, value in document.items():
        if isinstance(value, dict):
            tables += ["", f"[{key}]", *(f"{k} = {toml_value(v)}" for k, v in value.items())]
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for entry in value:
                tables += ["", f"[[{key}]]", *(f"{k} = {toml_value(v)}" for k, v in entry.items())]
        else:
            lines.append(f"{key} = {toml_value(value)}")
    return "\n".join(lines + tables) + "\n"


def toml_value(value: Any) -> str:
    """The TOML form of one value (an inline table for a dict)."""
    match value:
        case bool():
            return "true" if value else "false"
        case int() | float():
            return repr(value)
        case str():
            return msgspec.json.encode(value).decode()  # a JSON string is a TOML basic string
        case list():
            return "[" + ", ".join(toml_value(v) for v in value) + "]"
        case dict():
            return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"no TOML form for {value!r}")
