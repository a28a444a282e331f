"""`refplan plan`: exit codes per outcome, time limits checked, refusals on one line."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.plans import PlanOutcome
from services.cli import plan
from services.cli.exits import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.processes import Services

EXPECTED_EXIT = {
    PlanOutcome.SOLVED: EXIT_OK,
    PlanOutcome.GOAL_HOLDS: EXIT_OK,
    PlanOutcome.INVALID_GOAL: EXIT_USAGE,
    PlanOutcome.UNSOLVABLE: EXIT_FAILED,
    PlanOutcome.SEARCH_INCOMPLETE: EXIT_FAILED,
    PlanOutcome.TIMEOUT: EXIT_FAILED,
    PlanOutcome.OUT_OF_MEMORY: EXIT_FAILED,
    PlanOutcome.ERROR: EXIT_FAILED,
}


def test_every_outcome_has_the_readmes_exit_code() -> None:
    assert set(EXPECTED_EXIT) == set(PlanOutcome)
    for outcome, code in EXPECTED_EXIT.items():
        assert plan.exit_code_of(outcome) == code, outcome


@pytest.mark.parametrize("text", ["-1", "nan", "inf", "1e300", "soon"])
def test_a_time_limit_that_is_no_number_of_seconds_is_refused(
    capsys: pytest.CaptureFixture[str], text: str
) -> None:
    parser = argparse.ArgumentParser(prog="refplan plan")
    plan.add_arguments(parser)
    with pytest.raises(SystemExit) as exited:
        parser.parse_args(["(arm-empty omnirob)", "--time-limit-s", text])
    assert exited.value.code == EXIT_USAGE
    assert f"got {text!r}" in capsys.readouterr().err


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    running = Services(router, tmp_path)
    try:
        yield running
    finally:
        running.stop()


@pytest.mark.integration
def test_a_limit_above_the_planners_maximum_is_refused_on_one_line(services: Services) -> None:
    services.start("kb")
    services.start("planner")
    refused = services.cli("plan", "(arm-empty omnirob)", "--time-limit-s", "301")
    assert refused.returncode == EXIT_USAGE
    assert refused.stdout == ""
    assert refused.stderr.count("\n") == 1, refused.stderr
    assert "planner refused (invalid): time_limit_s=301.0 is out of range" in refused.stderr
    assert "seconds in (0, 300]" in refused.stderr
