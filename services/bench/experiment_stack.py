"""The stack a scenario runs: its stack file with the scenario's files put in.

A stack file names the files its services start from (`--scene`, `--disturbances`,
`--domain`, `--problem`, and the recorder's `--input NAME=FILE`); a scenario replaces
each of them where the stack has it: the scene, the domain and problem the scene names,
and the disturbance script (none: an empty script, so a stack that scripts the paper's
disturbance runs undisturbed). `--rate` (the simulation's real-time factor) is replaced
if asked. Rule: a scenario whose files the stack has no place for is refused (a scene
no service reads would silently run another world), naming the stack and the flag.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import msgspec

from services.runtime.config import ConfigError
from services.supervisor.stack import Stack, check_stack, dump_stack, load_stack

INPUT_FLAG = "--input"  # the recorder's NAME=FILE
EMPTY_SCRIPT = "# nobody disturbs this run\n"


@dataclass(frozen=True)
class StackFiles:
    """The files a run of a scenario starts from (absolute paths)."""

    scene: Path
    domain: Path
    problem: Path
    disturbances: Path | None
    rate: str | None = None  # None: the stack's own
    ready_timeout_s: float = 0.0  # each service's start-up bound at least this (0: the stack's)


def derive_stack(stack_file: Path, files: StackFiles, folder: Path) -> Path:
    """Write the derived stack into `folder` (with an empty script if there is no
    disturbance) and return its path; ConfigError if the stack cannot take the files."""
    stack = load_stack(stack_file)
    disturbances = files.disturbances
    if disturbances is None:
        disturbances = folder / "no-disturbances.toml"
        disturbances.write_text(EMPTY_SCRIPT)
    values = {
        "--scene": files.scene,
        "--domain": files.domain,
        "--problem": files.problem,
        "--disturbances": disturbances,
    }
    # An empty script goes only where the stack scripts one.
    optional = {"--disturbances"} if files.disturbances is None else set()
    derived = replaced(
        stack, {flag: str(path) for flag, path in values.items()}, str(stack_file), optional
    )
    if files.rate is not None:
        derived = replaced(derived, {"--rate": files.rate}, str(stack_file))
    derived = msgspec.structs.replace(
        derived,
        services=[
            msgspec.structs.replace(
                s, ready_timeout_s=max(s.ready_timeout_s, files.ready_timeout_s)
            )
            for s in derived.services
        ],
    )
    check_stack(derived, str(stack_file))
    path = folder / f"{stack.name}.toml"
    path.write_text(dump_stack(derived))
    return path


def replaced(
    stack: Stack, values: dict[str, str], where: str, optional: set[str] | None = None
) -> Stack:
    """`stack` with the value after each flag of `values` replaced in every command, and
    the recorder's `--input NAME=...` for the flag's name (`--scene` -> `scene=`); a flag
    no command has is an error unless it is `optional`."""
    used: set[str] = set()
    services = []
    for service in stack.services:
        command = list(service.command)
        for index, part in enumerate(command[:-1]):
            following = command[index + 1]
            if part in values:
                command[index + 1] = values[part]
                used.add(part)
            elif part == INPUT_FLAG and "=" in following:
                name = following.split("=", 1)[0]
                if (flag := f"--{name}") in values:
                    command[index + 1] = f"{name}={values[flag]}"
                    used.add(flag)
        services.append(msgspec.structs.replace(service, command=command))
    if missing := sorted(set(values) - used - (optional or set())):
        raise ConfigError(
            where,
            f"no service of stack {stack.name!r} takes {', '.join(missing)}: "
            "the scenario's files would not be used",
        )
    return msgspec.structs.replace(stack, services=services)
