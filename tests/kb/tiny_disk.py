"""A real full disk for tests: a small tmpfs mounted in the test's folder.

`fill()` writes a filler file until the file system says ENOSPC, `free()` removes it.
Mounting needs root (or a user namespace); without it the test is skipped, saying why.
"""

from __future__ import annotations

import errno
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

TINY_DISK_KIB = 256


class TinyDisk:
    def __init__(self, path: Path, size_kib: int = TINY_DISK_KIB) -> None:
        self.path = path
        self.size_kib = size_kib
        self._filler = path / "filler.bin"

    def fill(self) -> None:
        """Take every free block (a short write or ENOSPC marks the end). Refuses unless
        the folder is still the tiny file system (never fill the machine's own disk)."""
        stat = os.statvfs(self.path)
        if not os.path.ismount(self.path) or stat.f_blocks * stat.f_frsize > self.size_kib * 2048:
            raise AssertionError(f"{self.path} is not the {self.size_kib} KiB tmpfs any more")
        block = b"\0" * 4096
        with self._filler.open("ab", buffering=0) as file:
            while True:
                try:
                    if (file.write(block) or 0) < len(block):
                        break
                except OSError as error:
                    if error.errno != errno.ENOSPC:
                        raise
                    break

    def free(self) -> None:
        self._filler.unlink(missing_ok=True)


def mount_tiny_disk(path: Path, size_kib: int = TINY_DISK_KIB) -> Iterator[TinyDisk]:
    path.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size_kib}k", "tmpfs", str(path)],
        capture_output=True,
        text=True,
        timeout=10,
        check=False,
    )
    if done.returncode != 0 or os.statvfs(path).f_blocks * os.statvfs(path).f_frsize > (
        size_kib * 1024 * 2
    ):
        pytest.skip(f"cannot mount a tmpfs for a full disk: {done.stderr.strip()}")
    try:
        yield TinyDisk(path, size_kib)
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True, timeout=10, check=False)


@pytest.fixture
def tiny_disk(tmp_path: Path) -> Iterator[TinyDisk]:
    yield from mount_tiny_disk(tmp_path / "disk")
