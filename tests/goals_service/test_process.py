"""`python -m services.goals` as a process on real Zenoh, with the real kb."""

from __future__ import annotations

import queue
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.errors import ErrorCode
from schemas.goals import GOALS_MENU, GOALS_SESSION, MenuChoose, MenuOpen
from schemas.world import KB_UPDATE, Fact, StateUpdate
from services.runtime.bus import RequestError
from services.runtime.zenoh_bus import ZenohBus
from tests.cli.processes import Services
from tests.support.garbage import garbage_payloads
from tests.support.net import client_bus

pytestmark = pytest.mark.integration


@pytest.fixture
def services(router: ZenohBus, tmp_path: Path) -> Iterator[Services]:
    services = Services(router, tmp_path)
    try:
        yield services
    finally:
        services.stop()


def test_sessions_follow_the_kb_from_before_it_starts(router: ZenohBus, services: Services) -> None:
    services.start("goals", "--kb-timeout-s", "0.2")
    with client_bus(router.endpoint) as client:
        pushed: queue.Queue = queue.Queue()
        client.subscribe(GOALS_MENU, lambda view, key: pushed.put(view))
        opened = client.request(GOALS_SESSION, MenuOpen())
        assert (opened.session_id, opened.revision) == ("s1", -1)  # no kb yet
        view = client.request(GOALS_SESSION, MenuChoose(session_id="s1", entry="drop"))
        assert view.title == "put the cup on a furniture"
        assert [pushed.get(timeout=5) for _ in range(2)] == [opened, view]

        services.start("kb")  # publishes its state at start: the session catches up
        caught_up = pushed.get(timeout=10)
        assert caught_up.revision == 0 and caught_up.entries == view.entries

        nowhere = Fact(predicate="position", args=("cup1", "nowhere"))
        client.request(KB_UPDATE, StateUpdate(add=(nowhere,), source="test"))
        rebased = pushed.get(timeout=10)
        assert rebased.revision == 1 and rebased.dropped == ("action drop",)
        assert rebased.title == "what should the robot do?"

        with pytest.raises(RequestError) as error:
            client.request(GOALS_SESSION, MenuChoose(session_id="s1", entry="drop"))
        assert error.value.code == ErrorCode.INVALID and "'drop'" in error.value.reply.detail

        key = client.key(GOALS_SESSION)
        answers = [client.request_raw(key, p, 5.0) for p in garbage_payloads(300, seed=3)]
        assert all(a is not None and not a[0] for a in answers)
        assert client.request(GOALS_SESSION, MenuOpen()).session_id == "s2"
    assert "malformed payload #1 on refplan/default/goals/session" in services.log("goals")
