"""The shipped stacks record the files their decision services are started with, so that a
recording names the domain, problem and vocabulary the run really used."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from services.supervisor.stack import expand, load_stack

REPO = Path(__file__).resolve().parents[2]
STACKS = sorted((REPO / "deploy" / "stacks").glob("*.toml"))
FLAGS = {
    "--domain": "domain",
    "--problem": "problem",
    "--vocabulary": "vocabulary",
    "--scene": "scene",
}


def flag_values(command: list[str]) -> dict[str, str]:
    return {FLAGS[flag]: value for flag, value in itertools.pairwise(command) if flag in FLAGS}


@pytest.mark.parametrize("path", STACKS, ids=lambda p: p.name)
def test_the_recorder_records_the_files_the_services_are_started_with(path: Path) -> None:
    stack = load_stack(path)
    values = {
        "python": "python",
        "root": str(REPO),
        "recordings": "recordings",
        "stack": stack.name,
        "stack_file": str(path),
        "run_id": "run",
    }
    commands = {s.name: expand(s.command, values) for s in stack.services}
    recorder = commands["recorder"]
    inputs = dict(
        value.split("=", 1) for flag, value in itertools.pairwise(recorder) if flag == "--input"
    )
    assert inputs["stack"] == str(path)
    assert {"domain", "problem", "vocabulary"} <= set(inputs)
    for name, command in commands.items():
        for input_name, file in flag_values(command).items():
            assert inputs[input_name] == file, f"{path.name}: {name} {input_name}"
    for input_name in ("domain", "problem", "vocabulary"):
        assert Path(inputs[input_name]).is_file(), inputs[input_name]
    # The goals service reads the vocabulary beside the domain when not told otherwise.
    default = Path(inputs["domain"]).parent / "vocabulary.toml"
    if not any("--vocabulary" in c for c in commands.values()):
        assert Path(inputs["vocabulary"]) == default
