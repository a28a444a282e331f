"""Stack files: which services a system runs, how to start them, in which order.

A stack is TOML (`deploy/stacks/<name>.toml`):

    name = "foundation"
    [[services]]
    name = "recorder"
    command = ["{python}", "-m", "services.recorder", "--dir", "{recordings}", "--name", "{stack}"]
    [[services]]
    name = "kb"
    command = ["{python}", "-m", "services.kb", "--domain", "{root}/domains/household/domain.pddl"]
    after = ["recorder"]

Placeholders in commands: `{python}` (this interpreter), `{root}` (the repository),
`{recordings}`, `{stack}`, `{stack_file}` (this file), `{run_id}`. Unknown keys, unknown
dependencies, duplicate names and dependency cycles are errors that name the file and the
value.
"""

from __future__ import annotations

from pathlib import Path

import msgspec

from services.runtime.config import ConfigError, load_toml, toml_value


class ServiceSpec(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str
    command: list[str]
    after: list[str] = []
    ready_timeout_s: float = 60.0  # from process start to its liveliness token
    restart: bool = True
    env: dict[str, str] = {}


class Stack(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    name: str
    services: list[ServiceSpec]
    stop_grace_s: float = 5.0  # SIGTERM, then SIGKILL after this long


def load_stack(path: Path) -> Stack:
    stack = load_toml(path, Stack)
    check_stack(stack, str(path))
    return stack


def check_stack(stack: Stack, where: str) -> None:
    names = [s.name for s in stack.services]
    for name in names:
        if names.count(name) > 1:
            raise ConfigError(f"{where}: service {name!r} is defined {names.count(name)} times")
    for service in stack.services:
        if not service.command:
            raise ConfigError(f"{where}: service {service.name!r} has an empty command")
        for dependency in service.after:
            if dependency not in names:
                raise ConfigError(
                    f"{where}: service {service.name!r} runs after unknown "
                    f"service {dependency!r} (known: {', '.join(names)})"
                )
    start_order(stack, where)


def start_order(stack: Stack, where: str = "stack") -> list[ServiceSpec]:
    """Services in dependency order: repeatedly the first service in file order whose
    dependencies have all started (so the order is deterministic and reads like the file)."""
    pending = list(stack.services)
    started: set[str] = set()
    ordered: list[ServiceSpec] = []
    while pending:
        ready = next((s for s in pending if started.issuperset(s.after)), None)
        if ready is None:
            raise ConfigError(f"{where}: dependency cycle {_find_cycle(pending)}")
        pending.remove(ready)
        started.add(ready.name)
        ordered.append(ready)
    return ordered


def _find_cycle(pending: list[ServiceSpec]) -> str:
    """A cycle among services that can never start, as `a -> b -> a`."""
    by_name = {s.name: s for s in pending}
    path = [pending[0].name]
    while True:
        following = next(d for d in by_name[path[-1]].after if d in by_name)
        if following in path:
            return " -> ".join([*path[path.index(following) :], following])
        path.append(following)


def expand(command: list[str], values: dict[str, str]) -> list[str]:
    """Fill `{placeholder}`s; an unknown placeholder is an error naming it."""
    try:
        return [part.format_map(values) for part in command]
    except KeyError as error:
        raise ConfigError(
            f"unknown placeholder {{{error.args[0]}}} in command {command!r} "
            f"(known: {', '.join(sorted(values))})"
        ) from None


def dump_stack(stack: Stack) -> str:
    """The TOML text of `stack` (read back by `load_stack` as the same stack), for tools
    that derive a stack from a shipped one (e.g. a faster clock for a benchmark)."""
    lines = [f"name = {toml_value(stack.name)}", f"stop_grace_s = {toml_value(stack.stop_grace_s)}"]
    for service in stack.services:
        lines += ["", "[[services]]"]
        for field in msgspec.structs.fields(ServiceSpec):
            value = getattr(service, field.name)
            if field.name != "env":
                lines.append(f"{field.name} = {toml_value(value)}")
        if service.env:
            lines.append("[services.env]")
            lines += [f"{toml_value(k)} = {toml_value(v)}" for k, v in sorted(service.env.items())]
    return "\n".join(lines) + "\n"


def with_arguments(stack: Stack, extra: dict[str, list[str]]) -> Stack:
    """`stack` with `extra[name]` appended to the command of each service so named; a name
    the stack lacks is an error naming it."""
    unknown = set(extra) - {s.name for s in stack.services}
    if unknown:
        raise ConfigError(f"stack {stack.name!r} has no service {', '.join(sorted(unknown))}")
    return msgspec.structs.replace(
        stack,
        services=[
            msgspec.structs.replace(s, command=[*s.command, *extra.get(s.name, [])])
            for s in stack.services
        ],
    )
