"""Where a running stack can be found: its run-info file, and the claim of its port.

Rules:
- `refplan up` writes a `StackInfo` to `<recordings>/.stack.json` of its checkout (the
  recordings folder is git-ignored), so the CLI of that checkout talks to the stack this
  checkout started and to no other. $REFPLAN_STACK_INFO points the CLI at another file
  (a stack started with `--recordings DIR` writes `DIR/.stack.json`).
- It also claims its port in a folder of the user's own (`<tmp>/refplan-<uid>/ports/`,
  mode 0700), so a second `refplan up` on that port can name the run that holds it, and
  `--port N` of a CLI finds that stack's credentials.
- A file is believed only while the supervisor it names is alive (same pid and start
  time); otherwise it is stale and ignored. Both are removed when the stack stops.
- Files are written atomically with mode 0600 (they name where credentials are).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import msgspec

STACK_INFO_ENV = "REFPLAN_STACK_INFO"
STACK_INFO_NAME = ".stack.json"


class StackInfo(msgspec.Struct, frozen=True, kw_only=True):
    run_id: str
    stack: str
    router: str  # e.g. tcp/127.0.0.1:7447
    port: int
    namespace: str
    run_dir: str
    cli_credentials: str  # path of the command line's credentials file
    supervisor_pid: int
    supervisor_started: int  # its start time in clock ticks since boot, against pid reuse
    checkout: str  # the repository the supervisor ran from


def checkout_info_path(recordings: Path) -> Path:
    return recordings / STACK_INFO_NAME


def claims_dir() -> Path:
    """The user's own folder of port claims (made private if new)."""
    folder = Path(tempfile.gettempdir()) / f"refplan-{os.getuid()}" / "ports"
    folder.mkdir(parents=True, exist_ok=True)
    for part in (folder.parent, folder):
        if part.stat().st_uid == os.getuid():
            part.chmod(0o700)
    return folder


def claim_path(port: int) -> Path:
    return claims_dir() / f"{port}.json"


def _stat_fields(pid: int) -> list[str]:
    """The fields of /proc/<pid>/stat after the command name (which may hold spaces)."""
    text = Path(f"/proc/{pid}/stat").read_text()
    return text[text.rindex(")") + 2 :].split()


def process_start_time(pid: int) -> int:
    """When process `pid` started, in clock ticks since boot (field 22 of its stat)."""
    return int(_stat_fields(pid)[19])


def is_alive(info: StackInfo) -> bool:
    """Whether the supervisor that wrote `info` still runs (not a reused pid, no zombie)."""
    try:
        fields = _stat_fields(info.supervisor_pid)
    except (OSError, ValueError):
        return False
    return fields[0] != "Z" and int(fields[19]) == info.supervisor_started


def read(path: Path) -> StackInfo | None:
    """The stack described by `path` if its supervisor is alive; None if there is no such
    file, it is unreadable, or it is stale."""
    try:
        info = msgspec.json.decode(path.read_bytes(), type=StackInfo)
    except (OSError, msgspec.DecodeError, msgspec.ValidationError):
        return None
    return info if is_alive(info) else None


def claim_of(port: int) -> StackInfo | None:
    """The live stack of this user that holds `port`, if any."""
    return read(claim_path(port))


def live_run_ids() -> set[str]:
    """The run ids of this user's stacks that run now (from their port claims)."""
    return {info.run_id for path in claims_dir().glob("*.json") if (info := read(path)) is not None}


def write(path: Path, info: StackInfo) -> None:
    """Write `info` to `path` atomically (a reader never sees half a file), mode 0600."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as file:
        file.write(msgspec.json.encode(info))
    os.replace(temporary, path)


def remove(path: Path, info: StackInfo) -> None:
    """Remove `path` if it still describes `info`'s run (a later stack may own it now)."""
    with contextlib.suppress(OSError, msgspec.DecodeError, msgspec.ValidationError):
        if msgspec.json.decode(path.read_bytes(), type=StackInfo).run_id == info.run_id:
            path.unlink()
