"""Verification before acceptance on real Zenoh with the real kb, planner (Fast Downward)
and goals service: a goal every menu offers (relaxed-reachable, no two of its facts
mutex) that no plan achieves is shown impossible, stepped back from, marked, and never
submitted; an achievable one is offered once the planner found its plan."""

from __future__ import annotations

import queue
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.errors import ErrorCode
from schemas.goals import (
    GOALS_MENU,
    GOALS_SESSION,
    MenuChoose,
    MenuOpen,
    MenuSubmit,
    MenuView,
    VerdictStatus,
)
from services.runtime.bus import RequestError
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.processes import Services
from tests.support.net import client_bus

pytestmark = pytest.mark.integration

DATA = Path(__file__).parent / "data"
LAMPS = ["--domain", str(DATA / "lamps-domain.pddl"), "--problem", str(DATA / "lamps-problem.pddl")]


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    services = Services(router, tmp_path, world=LAMPS)
    try:
        services.start("kb")
        services.start("planner")
        services.start("goals", "--check-budget-s", "5")
        yield services
    finally:
        services.stop()


def verdict_of(pushed: queue.Queue[MenuView], session_id: str) -> MenuView:
    """The first pushed view of the session that is not being checked any more."""
    while True:
        view = pushed.get(timeout=60)
        checked = view.verdict is not None and view.verdict.status is not VerdictStatus.CHECKING
        if view.session_id == session_id and checked:
            return view


def test_an_impossible_goal_is_stepped_back_from_marked_and_refused(
    router: ZenohBus, services: Services
) -> None:
    with client_bus(router.endpoint) as client:
        pushed: queue.Queue[MenuView] = queue.Queue()
        client.subscribe(GOALS_MENU, lambda view, _key: pushed.put(view))

        def choose(session_id: str, entry: str) -> MenuView:
            return client.request(GOALS_SESSION, MenuChoose(session_id=session_id, entry=entry))

        client.request(GOALS_SESSION, MenuOpen(session_id="a"))
        for entry in ("photograph", "red", "green"):
            menu = choose("a", entry)
        complete = choose("a", "blue")
        assert complete.complete and complete.verdict is not None
        assert complete.verdict.status is VerdictStatus.CHECKING
        with pytest.raises(RequestError) as early:
            client.request(GOALS_SESSION, MenuSubmit(session_id="a", goal_id="g0"))
        assert early.value.code is ErrorCode.CONFLICT, "not before the planner's verdict"

        judged = verdict_of(pushed, "a")
        assert judged.verdict is not None and judged.verdict.status is VerdictStatus.IMPOSSIBLE
        assert "proved the goal unreachable" in judged.verdict.reason
        assert not judged.complete and judged.title == menu.title, "back one step"
        assert [e.label for e in judged.entries if e.impossible] == ["blue"]
        with pytest.raises(RequestError) as refused:
            client.request(GOALS_SESSION, MenuSubmit(session_id="a", goal_id="g1"))
        assert refused.value.code is ErrorCode.INVALID

        # Another session on the same world finds the entry marked, and cannot take it.
        client.request(GOALS_SESSION, MenuOpen(session_id="b"))
        for entry in ("photograph", "red"):
            choose("b", entry)
        assert choose("b", "green").entries == judged.entries
        with pytest.raises(RequestError) as marked:
            choose("b", "blue")
        assert marked.value.code is ErrorCode.INVALID
        assert "proved impossible" in marked.value.reply.detail

        # Two lamps of the three: the planner finds the plan.
        choose("a", "red")
        achievable = verdict_of(pushed, "a")
        assert achievable.complete and achievable.verdict is not None
        assert achievable.verdict.status is VerdictStatus.ACHIEVABLE
    assert "check of photograph: red; green; blue: unsolvable" in services.log("goals")


def test_the_session_command_waits_for_the_verdict_and_never_submits_an_impossible_goal(
    services: Services,
) -> None:
    chosen = ["--choose", "photograph", "--choose", "red", "--choose", "green"]
    impossible = services.cli("session", *chosen, "--choose", "blue", "--submit")
    assert impossible.returncode == 2, impossible.stderr
    assert "not submitted: impossible: photograph: red; green; blue" in impossible.stderr
    assert "Traceback" not in impossible.stderr
    # A later session finds the entry marked: the choice itself is refused.
    again = services.cli("session", *chosen, "--choose", "blue")
    assert again.returncode == 2 and "proved impossible" in again.stderr, again.stderr
    possible = services.cli("session", *chosen, "--choose", "green")
    assert possible.returncode == 0, possible.stderr
    assert "checked: the planner found a plan" in possible.stdout
