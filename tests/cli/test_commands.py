"""The CLI commands as processes against real services (kb, planner, skills, executor)."""

from __future__ import annotations

import json
import selectors
from collections.abc import Iterator
from pathlib import Path
from typing import IO

import pytest

from services.runtime.zenoh_bus import ZenohBus
from tests.cli.processes import FAST_SKILLS, Services

pytestmark = pytest.mark.integration

DROP = ["--action", "drop", "--arg", "cup1", "--arg", "dining-table"]
PLAN_STEPS = [
    "(approach omnirob shelf-left pantry)",
    "(grasp omnirob cup1 shelf-left)",
    "(move omnirob kitchen pantry)",
    "(approach omnirob dining-table kitchen)",
    "(drop omnirob cup1 dining-table)",
]


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    services = Services(router, tmp_path)
    try:
        yield services
    finally:
        services.stop()


def read_line(stream: IO[str] | None, timeout_s: float) -> str:
    """The next line of a child's output, waiting at most `timeout_s` for it to start."""
    assert stream is not None
    with selectors.DefaultSelector() as selector:
        selector.register(stream, selectors.EVENT_READ)
        assert selector.select(timeout_s), f"no output within {timeout_s} s"
    return stream.readline()


def test_state_prints_the_kbs_facts_in_pddl(services: Services) -> None:
    services.start("kb")
    result = services.cli("state")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "revision 0 of fetch-cup (household): 14 facts"
    assert "(= (position cup1) shelf-left)" in lines and "(arm-empty omnirob)" in lines
    only = services.cli("state", "--predicate", "in", "--arg", "_", "--arg", "pantry")
    assert only.stdout.splitlines()[1:] == [
        "(= (in omnirob) pantry)",
        "(= (in shelf-left) pantry)",
        "(= (in shelf-right) pantry)",
    ]
    as_json = json.loads(services.cli("state", "--json").stdout)
    assert as_json["revision"] == 0 and as_json["domain"] == "household"
    refused = services.cli("state", "--predicate", "positon")
    assert refused.returncode == 2
    assert "unknown predicate or function 'positon' (did you mean position?; known: " in (
        refused.stderr
    )
    # A misspelt or missing object is an error, not "0 facts".
    missing = services.cli("state", "--predicate", "position", "--arg", "cup2")
    assert missing.returncode == 2 and missing.stdout == ""
    assert "--arg 'cup2': unknown object 'cup2' (did you mean cup1?; known: cup1, " in (
        missing.stderr
    )
    too_many = services.cli("state", "--predicate", "in", "--arg", "_", "--arg", "_", "--arg", "x")
    assert too_many.returncode == 2 and "in has 2 argument(s) (with its value), got 3" in (
        too_many.stderr
    )


def test_plan_asks_the_planner_from_the_current_revision(services: Services) -> None:
    services.start("kb")
    services.start("planner")
    raw = services.cli("plan", "(= (position cup1) dining-table)")
    assert raw.returncode == 0, raw.stderr
    assert raw.stdout.splitlines() == [
        "goal: (= (position cup1) dining-table)",
        "solved at revision 0: 5 steps, cost 5",
        *[f"  {i}. {step}" for i, step in enumerate(PLAN_STEPS, 1)],
    ]
    action = services.cli("plan", *DROP, "--json")
    reply = json.loads(action.stdout)
    assert reply["outcome"] == "solved" and reply["revision"] == 0
    assert [s["action"] for s in reply["steps"]][-1] == "drop"
    either = services.cli("plan", "--action", "drop", "--arg", "?f=shelf-right,dining-table")
    assert "solved at revision 0: 4 steps" in either.stdout  # the cheaper of the two
    assert "goal: drop: " in either.stdout and "choice-" not in either.stdout  # no internals
    holds = services.cli("plan", "(= (position cup1) shelf-left)")
    assert holds.returncode == 0 and "goal_holds at revision 0" in holds.stdout
    invalid = services.cli("plan", "(= (position cup9) shelf-left)")
    assert invalid.returncode == 2 and "unknown object 'cup9'" in invalid.stdout
    bad_arg = services.cli("plan", "--action", "drop", "--arg", "cup1", "--arg", "me")
    assert bad_arg.returncode == 2
    assert "?f of drop must be a furniture: 'me' is a human" in bad_arg.stderr


def test_goal_follows_the_executor_to_the_end_and_watch_sees_it(services: Services) -> None:
    for name in ("kb", "planner"):
        services.start(name)
    services.start("skills", *FAST_SKILLS)
    services.start("executor")
    watch = services.cli_background("watch", "--deltas", "--count", "17")
    try:
        assert read_line(watch.stderr, 20).startswith("watching execution events and kb deltas")
        result = services.cli("goal", *DROP, "--id", "g1")
        assert result.returncode == 0, result.stderr
        out = watch.communicate(timeout=20)[0].splitlines()
    finally:
        watch.kill()
        watch.wait()
    lines = result.stdout.splitlines()
    assert lines[0] == "g1 accepted: drop: omnirob; cup1; dining-table"
    assert lines[1] == f"g1 plan g1@0 at revision 0: {' '.join(PLAN_STEPS)}"
    assert lines[2] == "g1 step 1 (approach omnirob shelf-left pantry) (skill g1/1)"
    assert lines[-1] == "g1 reached at revision 5"
    assert len(lines) == 1 + 1 + 2 * 5 + 1
    # watch: the same 12 events, plus one delta per step, in PDDL syntax.
    assert [line for line in out if line.startswith("g1 ")] == lines[1:]
    assert (
        "kb r5 skill, expected: -(= (position cup1) omnirob) +(arm-empty omnirob) "
        "+(= (position cup1) dining-table)" in out
    )
    assert watch.returncode == 0


def test_goal_failure_no_wait_and_cancel(services: Services) -> None:
    for name in ("kb", "planner"):
        services.start(name)
    services.start("skills", "--duration", "*=500", "--step-period-s", "0.02")  # 10 s a skill
    services.start("executor")
    failed = services.cli("goal", "(= (position cup1) nowhere)", "--id", "g-no")
    assert failed.returncode == 1
    assert failed.stdout.splitlines()[-1].startswith("g-no failed: ")
    follower = services.cli_background("goal", *DROP, "--id", "g2")
    try:
        assert read_line(follower.stdout, 20).startswith("g2 accepted")
        busy = services.cli("goal", *DROP, "--id", "g3", "--no-wait")
        assert busy.returncode == 1 and "busy with goal 'g2'" in busy.stderr
        cancelled = services.cli("goal", "--cancel", "g2")
        assert cancelled.returncode == 0 and cancelled.stdout == "g2 cancel accepted\n"
        followed = follower.communicate(timeout=20)[0].splitlines()
    finally:
        follower.kill()
        follower.wait()
    assert followed[-1] == "g2 cancelled" and follower.returncode == 1
    misspelt = services.cli("goal", "(= (position cup9) shelf-left)", "--no-wait")
    assert misspelt.returncode == 2
    assert "unknown object 'cup9' (did you mean cup1?; known: " in misspelt.stderr
    unknown = services.cli("goal", "--cancel", "g9")
    assert unknown.returncode == 2 and "no active goal 'g9'" in unknown.stderr
    submitted = services.cli("goal", *DROP, "--id", "g4", "--no-wait")
    assert submitted.returncode == 0 and submitted.stdout.startswith("g4 accepted")
