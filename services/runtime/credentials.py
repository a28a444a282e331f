"""Per-run credentials for Zenoh's user/password authentication.

Rules:
- `refplan up` makes one user per service of the stack and one for the command line,
  each with a fresh random password, in `<run folder>/credentials/` (folder 0700, files
  0600: readable by the user who started the run only). The router reads the dictionary
  `users.txt` (`user:password` lines, Zenoh's format).
- A service finds its own file in $REFPLAN_CREDENTIALS (set by the supervisor); the CLI
  finds the command line's through the run-info file (see `stackinfo`).
- A credentials file that is missing, unreadable, not private or malformed is an error
  naming the file: a service never falls back to connecting without credentials.
"""

from __future__ import annotations

import os
import secrets
import stat
from collections.abc import Iterable
from pathlib import Path

import msgspec

from services.runtime.config import ConfigError

CREDENTIALS_ENV = "REFPLAN_CREDENTIALS"
CLI_USER = "cli"
DICTIONARY = "users.txt"
PASSWORD_BYTES = 24


class Credentials(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    user: str
    password: str

    def zenoh_auth(self) -> dict[str, object]:
        """The `transport` fragment of a Zenoh config that logs in as this user."""
        return {"auth": {"usrpwd": {"user": self.user, "password": self.password}}}


def credentials_dir(run_dir: Path) -> Path:
    return run_dir / "credentials"


def credentials_file(run_dir: Path, user: str) -> Path:
    return credentials_dir(run_dir) / f"{user}.json"


def dictionary_file(run_dir: Path) -> Path:
    return credentials_dir(run_dir) / DICTIONARY


def generate(run_dir: Path, users: Iterable[str]) -> dict[str, Path]:
    """Fresh credentials for each of `users` under `run_dir`, plus the router's
    dictionary; returns each user's file. A user name must be a plain word (it becomes
    a file name and a line of the dictionary)."""
    folder = credentials_dir(run_dir)
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o700)
    files: dict[str, Path] = {}
    lines: list[str] = []
    for user in users:
        if not user or not all(c.isalnum() or c in "-_" for c in user):
            raise ConfigError(f"user name {user!r} must be letters, digits, '-' or '_'")
        credentials = Credentials(user=user, password=secrets.token_urlsafe(PASSWORD_BYTES))
        files[user] = _write_private(
            credentials_file(run_dir, user), msgspec.json.encode(credentials)
        )
        lines.append(f"{credentials.user}:{credentials.password}\n")
    _write_private(dictionary_file(run_dir), "".join(lines).encode())
    return files


def load(path: Path) -> Credentials:
    """The credentials in `path`; ConfigError naming the file if they cannot be used."""
    try:
        mode = path.stat().st_mode
        raw = path.read_bytes()
    except OSError as error:
        raise ConfigError(f"credentials {path}: {error.strerror}") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ConfigError(
            f"credentials {path}: mode {stat.S_IMODE(mode):o} lets others read it (want 600)"
        )
    try:
        return msgspec.json.decode(raw, type=Credentials)
    except (msgspec.DecodeError, msgspec.ValidationError) as error:
        raise ConfigError(f"credentials {path}: {error}") from None


def from_environment() -> Credentials | None:
    """The credentials named by $REFPLAN_CREDENTIALS; None when it is not set (a
    service started by hand against a router without authentication)."""
    path = os.environ.get(CREDENTIALS_ENV)
    return load(Path(path)) if path else None


def _write_private(path: Path, content: bytes) -> Path:
    """Write `content` to a new file only its owner can read (never briefly wider)."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        os.fchmod(fd, 0o600)
        os.write(fd, content)
    finally:
        os.close(fd)
    return path
