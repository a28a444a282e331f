"""Let the tools hold the line: lint and type-check as part of the suite."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "command",
    [
        ["ruff", "check", "schemas", "services", "tests"],
        ["ruff", "format", "--check", "schemas", "services", "tests"],
        ["mypy"],  # files and strictness from pyproject.toml: schemas/ and services/
    ],
    ids=["ruff", "format", "mypy"],
)
def test_tool_is_clean(command: list[str]) -> None:
    result = subprocess.run(
        [sys.executable, "-m", *command], cwd=REPO, capture_output=True, text=True, timeout=240
    )
    assert result.returncode == 0, result.stdout + result.stderr
