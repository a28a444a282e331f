"""`refplan session` as a process against real services: quit, back, misspellings, the
offer to submit, following the run, and sessions closed however the command ends."""

from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.goals import GOALS_MENU, MenuView
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.conftest import REPO
from tests.cli.processes import FAST_SKILLS, Services
from tests.cli.test_commands import read_line

pytestmark = pytest.mark.integration

SESSION_HEADER = re.compile(r"^\[(cli-[0-9a-f]+) @ revision 0\] what should the robot do\?$")


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    services = Services(router, tmp_path)
    try:
        yield services
    finally:
        services.stop()


@pytest.fixture
def closed_views(router: ZenohBus) -> queue.Queue[MenuView]:
    """Every session view the goals service publishes marked closed."""
    closed: queue.Queue[MenuView] = queue.Queue()
    router.subscribe(GOALS_MENU, lambda view, _key: view.closed and closed.put(view))
    return closed


def session(services: Services, typed: str, *argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "services.cli.main", "session", *argv],
        env=services.env,
        cwd=REPO,
        input=typed,
        capture_output=True,
        text=True,
        timeout=60,
    )


def session_id(stdout: str) -> str:
    match = SESSION_HEADER.match(stdout.splitlines()[0])
    assert match, stdout
    return match.group(1)


@pytest.mark.parametrize("typed", ["q\n", "", "drop\nquit\n", "drop\n0\nq\n"])
def test_quit_or_end_of_input_ends_cleanly_and_closes_the_session(
    services: Services, closed_views: queue.Queue[MenuView], typed: str
) -> None:
    services.start("kb")
    services.start("goals")
    result = session(services, typed)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr and "no goal submitted" in result.stderr
    assert closed_views.get(timeout=10).session_id == session_id(result.stdout)


def test_a_goal_chosen_with_back_and_misspellings_is_offered_submitted_and_followed(
    services: Services,
) -> None:
    for name in ("kb", "goals", "planner"):
        services.start(name)
    services.start("skills", *FAST_SKILLS)
    services.start("executor")
    # dorp: misspelt; 2 = drop; b back to the actions; 2 again; 0 = the dining table;
    # n is no answer, so the question comes again; y submits.
    result = session(services, "dorp\n2\nb\n2\n0\nn\ny\n")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "no such entry: 'dorp'" in out and "did you mean drop?" in out
    assert out.count("what should the robot do?") == 2  # the start, and after back
    assert "  goal: drop: the robot [omnirob]; the cup [cup1]; the dining table" in out
    assert out.count("submit this goal to the robot? [y]es, [b]ack, [q]uit:") == 2
    assert "choice-" not in out + result.stderr
    submitted = re.search(
        r"^(cli-[0-9a-f]+) submitted: put the cup on the dining table$", result.stderr, re.M
    )
    assert submitted, result.stderr
    assert out.splitlines()[-1] == f"{submitted.group(1)} reached at revision 5"


def test_scripted_choices_and_their_errors(services: Services) -> None:
    services.start("kb")
    services.start("goals")
    misspelt = session(services, "", "--choose", "drop", "--choose", "the dinning table")
    assert misspelt.returncode == 2, misspelt.stderr
    assert "did you mean the dining table?" in misspelt.stderr
    incomplete = session(services, "", "--choose", "drop", "--submit")
    assert incomplete.returncode == 2
    assert "the goal is not complete yet: put the cup on a furniture" in (incomplete.stderr)
    json_alone = session(services, "", "--json")
    assert json_alone.returncode == 2 and "--json needs --choose" in json_alone.stderr
    for result in (misspelt, incomplete, json_alone):
        assert "Traceback" not in result.stderr


def test_a_killed_session_command_has_its_session_closed(
    services: Services, closed_views: queue.Queue[MenuView]
) -> None:
    services.start("kb")
    services.start("goals")
    with subprocess.Popen(
        [sys.executable, "-m", "services.cli.main", "session"],
        env=services.env,
        cwd=REPO,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    ) as process:
        try:
            opened = session_id(read_line(process.stdout, 20))
            os.kill(process.pid, signal.SIGKILL)  # no MenuClose: only its token goes
        finally:
            process.kill()
    assert closed_views.get(timeout=10).session_id == opened
