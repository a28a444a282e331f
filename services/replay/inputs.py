"""The files a run was decided from, as its recording's metadata carries them.

Each input is a metadata record `refplan.input.<name>` (see `services.recorder.provenance`):
its text in `content`, or, for a file too large to inline, its `path` and `sha256`, and
then the file must still be at that path with that hash.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from pathlib import Path

from services.recorder.provenance import INPUT_METADATA_PREFIX, resolve_recorded
from services.replay.errors import ReplayError

RunFiles = Mapping[str, str]  # input name (domain, problem, ...) -> the file's text


def run_files(metadata: Mapping[str, Mapping[str, str]], where: Path) -> dict[str, str]:
    """Every run input of `metadata`, by name. Raises ReplayError naming the input if one
    recorded by path is missing or changed."""
    files: dict[str, str] = {}
    for record_name, record in metadata.items():
        if record_name.startswith(INPUT_METADATA_PREFIX):
            name = record_name.removeprefix(INPUT_METADATA_PREFIX)
            files[name] = _text_of(name, record, where)
    return files


def recorded_names(metadata: Mapping[str, Mapping[str, str]]) -> dict[str, str]:
    """How errors name each recorded input: its recorded path, marked as such."""
    return {
        name.removeprefix(INPUT_METADATA_PREFIX): f"{record.get('path', name)} (as recorded)"
        for name, record in metadata.items()
        if name.startswith(INPUT_METADATA_PREFIX)
    }


def _text_of(name: str, record: Mapping[str, str], where: Path) -> str:
    if "content" in record:
        return record["content"]
    path = resolve_recorded(record.get("path", ""))
    expected = record.get("sha256", "")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ReplayError(
            f"{where}: the run's {name} is not stored in the recording (only its path and "
            f"hash), and {str(path)!r} cannot be read: {error.strerror}"
        ) from None
    if hashlib.sha256(data).hexdigest() != expected:
        raise ReplayError(
            f"{where}: the run's {name} {str(path)!r} has changed since the run "
            f"(sha256 {expected[:12]}... recorded)"
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ReplayError(f"{where}: the run's {name} {str(path)!r} is not UTF-8 text") from None


def require(files: RunFiles, names: tuple[str, ...], needed_by: str, where: Path) -> None:
    """Raise ReplayError if an input `needed_by` a service is not among `files`."""
    missing = [name for name in names if name not in files]
    if missing:
        records = ", ".join(INPUT_METADATA_PREFIX + name for name in missing)
        present = ", ".join(sorted(files)) or "none"
        raise ReplayError(
            f"{where}: the recording does not say which {' and '.join(missing)} the run used "
            f"(no metadata {records}; inputs recorded: {present}), which the {needed_by} "
            "needs; recorded before recordings carried their inputs? give "
            + " ".join(f"--{name} FILE" for name in missing)
        )
