"""Exit codes without a running system (1) and for bad arguments (2), with the reason."""

from __future__ import annotations

import pytest

from services.cli.main import main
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
