"""Exit codes without a running system (1) and for bad arguments (2), with the reason."""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Iterator

import pytest

from services.cli import goal
from services.cli.goal_args import goal_from_args
from services.cli.main import COMMANDS, EXIT_BROKEN_PIPE, build_parser, main, plain
from services.pddl import Domain
from tests.cli.conftest import DOMAIN, PROBLEM, REPO
from tests.support.net import free_port

DROP = ["--action", "drop", "--arg", "cup1"]


@pytest.mark.parametrize(
    "argv",
    [
        ["state"],
        ["plan", "(arm-empty omnirob)"],
        ["plan", *DROP],
        ["goal", "(arm-empty omnirob)"],
        ["goal", "--cancel", "g1"],
        ["watch"],
        ["status"],
    ],
)
def test_no_router_exits_1_naming_it(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    port = free_port()
    assert main([*argv, "--port", str(port), "--timeout", "0.3"]) == 1
    captured = capsys.readouterr()
    assert f"no router on tcp/127.0.0.1:{port}: is `refplan up` running?" in (
        captured.err + captured.out
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan"], "give either a PDDL goal or --action"),
        (["goal", "(arm-empty omnirob)", *DROP], "give either a PDDL goal or --action"),
        (["goal", "--arg", "cup1", "(arm-empty omnirob)"], "--arg needs --action"),
        (["goal", "--cancel", "g1", "(arm-empty omnirob)"], "--cancel takes no goal"),
        (["state", "--arg", "cup1"], "--arg needs --predicate"),
    ],
)
def test_bad_arguments_exit_2_before_connecting(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "--port", str(free_port()), "--timeout", "0.3"]) == 2
    assert message in capsys.readouterr().err


def test_every_command_explains_itself(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ("state", "plan", "goal", "watch"):
        with pytest.raises(SystemExit) as done:
            main([command, "--help"])
        assert done.value.code == 0
        text = capsys.readouterr().out
        assert f"usage: refplan {command}" in text and "--port" in text


@pytest.mark.parametrize(
    ("argv", "code"),
    [
        (["--help"], 0),  # argparse itself ignores a closed pipe
        (["goal", "--help"], 0),
        (["gen", "household", "--objects", "5"], EXIT_BROKEN_PIPE),
        (
            ["menu", "--domain", str(DOMAIN), "--problem", str(PROBLEM), "--json"],
            EXIT_BROKEN_PIPE,
        ),
    ],
)
def test_a_reader_that_went_away_is_no_error(argv: list[str], code: int) -> None:
    """`refplan ... | head -1`: here the reader is gone before the first write."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        result = subprocess.run(
            [sys.executable, "-m", "services.cli.main", *argv],
            cwd=REPO,
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=60,
        )
    finally:
        os.close(write_end)
    assert result.returncode == code, result.stderr
    assert result.stderr == ""


def test_version_comes_from_the_package_metadata() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "--version"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 0
    assert result.stdout == f"refplan {importlib.metadata.version('refplan')}\n"


def every_parser(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                yield from every_parser(child)


def test_help_is_plain_text_everywhere() -> None:
    parsers = list(every_parser(build_parser()))
    assert len(parsers) > len(COMMANDS)  # bench's own subcommands too
    for parser in parsers:
        text = parser.format_help()
        assert not re.search(r"``|:[a-z]+:`|\*\*", text), f"{parser.prog}:\n{text}"
    assert plain("``a`` and :mod:`services.bench` and **b**") == "a and services.bench and b"


def test_the_goal_examples_fit_the_default_world(domain: Domain, fetch_cup: dict[str, str]) -> None:
    parser = argparse.ArgumentParser()
    goal.add_arguments(parser)
    examples = [
        shlex.split(line)[2:]
        for line in goal.EXAMPLES.splitlines()
        if line.strip().startswith("refplan goal") and "--cancel" not in line
    ]
    assert len(examples) == 3
    for argv in examples:
        goal_from_args(parser.parse_args(argv), domain, fetch_cup)  # raises if it does not fit
