"""How one run's recording is split into part files, and how they are named.

A run is recorded to `<run>.mcap`; a recorder that restarts within the run, or that gave up
a part on a full disk, continues in `<run>.part2.mcap`, `<run>.part3.mcap`, ... Together
they are one logical recording (`runs.open_run`).
"""

from __future__ import annotations

import re
from pathlib import Path

SUFFIX = ".mcap"
_PART = re.compile(r"^(?P<run>.+)\.part(?P<number>[0-9]+)$")


def run_stem(path: Path) -> str:
    """The run's name of any of its part files: `r.part3.mcap` -> `r`."""
    stem = path.name.removesuffix(SUFFIX)
    match = _PART.match(stem)
    return match.group("run") if match else stem


def part_number(path: Path) -> int:
    """1 for `<run>.mcap`, N for `<run>.partN.mcap`."""
    match = _PART.match(path.name.removesuffix(SUFFIX))
    return int(match.group("number")) if match else 1


def part_path(first: Path, number: int) -> Path:
    """Part `number` of the run whose first part is (or would be) `first`."""
    stem = run_stem(first)
    name = f"{stem}{SUFFIX}" if number == 1 else f"{stem}.part{number}{SUFFIX}"
    return first.with_name(name)


def next_part(path: Path) -> Path:
    """The first part of `path`'s run after every part that exists now (N >= 2)."""
    number = max([part_number(p) for p in run_parts(path)] + [1]) + 1
    return part_path(path, number)


def run_parts(path: Path) -> list[Path]:
    """Every existing part file of `path`'s run, in part order (`path` itself included if
    it exists)."""
    stem = run_stem(path)
    found = [
        p
        for p in path.parent.glob(f"{glob_escape(stem)}*{SUFFIX}")
        if p.is_file() and run_stem(p) == stem
    ]
    return sorted(found, key=part_number)


def glob_escape(text: str) -> str:
    return re.sub(r"([*?\[])", r"[\1]", text)
