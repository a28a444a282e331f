"""The metadata records a recording starts with: what ran, from which code, configured how,
and the files the run was decided from.

Each record is a flat `dict[str, str]` (MCAP metadata), written before the first message so
a recording cut short by a crash still has it. The wall-clock start time appears here and
nowhere else: it names the run for people and decides nothing.

Run inputs (domain, problem, vocabulary, stack, later the scene) are one record each,
`refplan.input.<name>`, with `path`, `sha256` and `size_bytes`, and the file's text in
`content` when it is UTF-8 and at most `INLINE_LIMIT_BYTES`: then the recording alone is
enough to re-decide the run on another machine. A larger or binary file is recorded by path
and hash only; whoever replays it needs that file, and the hash says whether it is the same.
"""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import importlib.metadata
import platform
import re
import subprocess
from collections.abc import Mapping
from pathlib import Path

from services.recorder.errors import RecorderError

RUN_METADATA = "refplan.run"
PACKAGES_METADATA = "refplan.packages"
CONFIG_METADATA = "refplan.config"
INPUT_METADATA_PREFIX = "refplan.input."
INLINE_LIMIT_BYTES = 4 * 1024 * 1024

PROJECT_DISTRIBUTION = "refplan"
REPO_ROOT = Path(__file__).resolve().parents[2]
UNKNOWN = "unknown"
_GIT_TIMEOUT_S = 5.0
_REQUIREMENT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*")


def git_commit(repo: Path = REPO_ROOT) -> str:
    """`git rev-parse HEAD` of `repo`, suffixed `+dirty` if tracked files changed; "unknown"
    when there is no git or no repository."""
    head = _git(repo, "rev-parse", "HEAD")
    if head is None:
        return UNKNOWN
    changes = _git(repo, "status", "--porcelain", "--untracked-files=no")
    return f"{head}+dirty" if changes else head


def _git(repo: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", "-C", str(repo), *args],
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def package_versions(distribution: str = PROJECT_DISTRIBUTION) -> dict[str, str]:
    """Installed versions of `distribution` and of its runtime requirements (extras left
    out); "unknown" for one that is not installed."""
    try:
        requirements = importlib.metadata.requires(distribution) or []
    except importlib.metadata.PackageNotFoundError:
        return {distribution: UNKNOWN}
    names = [distribution]
    for requirement in requirements:
        match = _REQUIREMENT_NAME.match(requirement)
        if match and "extra ==" not in requirement:
            names.append(match.group(0))
    return {name: installed_version(name) for name in names}


def installed_version(name: str) -> str:
    """The installed version of distribution `name`, or "unknown"."""
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return UNKNOWN


def _run_record(
    *, run_id: str, stack: str, namespace: str, started_at: datetime.datetime
) -> dict[str, str]:
    return {
        "run_id": run_id,
        "stack": stack,
        "namespace": namespace,
        "git_commit": git_commit(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "started_at_utc": started_at.astimezone(datetime.UTC).isoformat(timespec="seconds"),
    }


def portable_path(path: Path) -> str:
    """How a recording names a file: relative to the checkout when it lies inside it
    (`domains/household/domain.pddl`, the same on every machine), absolute otherwise."""
    resolved = path.resolve()
    try:
        return resolved.relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return str(resolved)


def resolve_recorded(recorded: str, root: Path = REPO_ROOT) -> Path:
    """The file a recorded path names on this machine (a relative one: in this checkout)."""
    path = Path(recorded)
    return path if path.is_absolute() else root / path


def input_record(path: Path) -> dict[str, str]:
    """The metadata record of one run input: its path (`portable_path`), hash and size, and its text
    if it is UTF-8 of at most `INLINE_LIMIT_BYTES`. Raises RecorderError naming the file if
    it cannot be read."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise RecorderError(f"run input {str(path)!r}: cannot read: {error.strerror}") from None
    record = {
        "path": portable_path(path),
        "sha256": hashlib.sha256(data).hexdigest(),
        "size_bytes": str(len(data)),
    }
    if len(data) <= INLINE_LIMIT_BYTES:
        with contextlib.suppress(UnicodeDecodeError):  # binary: path and hash only
            record["content"] = data.decode("utf-8")
    return record


def metadata_records(
    *,
    run_id: str,
    stack: str,
    namespace: str,
    started_at: datetime.datetime,
    config: Mapping[str, str],
    inputs: Mapping[str, Path] | None = None,
) -> dict[str, dict[str, str]]:
    """Every metadata record of a run, by record name; `inputs` are the run's files by
    input name (`domain`, `problem`, `vocabulary`, `stack`, ...)."""
    records = {
        RUN_METADATA: _run_record(
            run_id=run_id, stack=stack, namespace=namespace, started_at=started_at
        ),
        PACKAGES_METADATA: package_versions(),
        CONFIG_METADATA: dict(config),
    }
    for name, path in (inputs or {}).items():
        records[INPUT_METADATA_PREFIX + name] = input_record(path)
    return records
