"""The goals service over the in-memory bus: sessions, pushes, rebases, bad input."""

from __future__ import annotations

import queue
from collections.abc import Iterator

import msgspec
import pytest

from schemas.errors import ErrorCode
from schemas.goals import GOALS_MENU, GOALS_SESSION, MenuBack, MenuChoose, MenuClose, MenuOpen
from schemas.world import KB_QUERY, KB_STATE, Fact, WorldState
from services.goals.service import GoalsService
from services.goals.sessions import NO_REVISION, SessionTable
from services.pddl import Problem, State
from services.runtime.bus import RequestError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.support.garbage import garbage_payloads


def world(problem: Problem, revision: int, state: State | None = None, **changes) -> WorldState:
    """The kb's state message for `state` (default: the problem's initial state)."""
    facts = sorted(problem.init if state is None else state)
    message = WorldState(
        revision=revision,
        domain=problem.domain.name,
        problem=problem.name,
        objects=dict(sorted(problem.all_objects().items())),
        facts=tuple(Fact(predicate=f.predicate, args=f.args) for f in facts),
        stamp_ns=revision * 100,
    )
    return msgspec.structs.replace(message, **changes)


class Rig:
    """A goals service, a client that records every pushed view, and a test kb."""

    def __init__(self, table: SessionTable) -> None:
        self.network = MemoryNetwork()
        self.goals_bus = MemoryBus(self.network, service="goals")
        self.client = MemoryBus(self.network, service="client")
        self.kb = MemoryBus(self.network, service="kb")
        self.pushed: queue.Queue = queue.Queue()
        self.client.subscribe(GOALS_MENU, lambda view, key: self.pushed.put((key, view)))
        self.service = GoalsService(self.goals_bus, table)
        self.service.start()

    def request(self, message):
        return self.client.request(GOALS_SESSION, message, timeout_s=5)

    def next_push(self):
        return self.pushed.get(timeout=5)

    def close(self) -> None:
        for bus in (self.goals_bus, self.client, self.kb):
            bus.close()


@pytest.fixture
def rig(table: SessionTable) -> Iterator[Rig]:
    rig = Rig(table)
    yield rig
    rig.close()


def test_open_choose_back_close_reply_and_push_the_view(rig: Rig) -> None:
    opened = rig.request(MenuOpen())
    assert opened.session_id == "s1" and opened.revision == NO_REVISION
    assert rig.next_push() == ("refplan/default/goals/menu/s1", opened)
    chosen = rig.request(MenuChoose(session_id="s1", entry="grasp"))
    assert chosen.title.startswith("grasp") and rig.next_push()[1] == chosen
    assert rig.request(MenuBack(session_id="s1")) == opened
    assert rig.next_push()[1] == opened
    assert rig.request(MenuOpen(session_id="mine")).session_id == "mine"
    rig.next_push()
    closed = rig.request(MenuClose(session_id="s1"))
    assert closed == msgspec.structs.replace(opened, closed=True)
    assert rig.next_push() == ("refplan/default/goals/menu/s1", closed), "subscribers see it"
    with pytest.raises(RequestError) as error:
        rig.request(MenuChoose(session_id="s1", entry="0"))
    assert error.value.code == ErrorCode.NOT_FOUND
    assert "no open session 's1' (open: mine)" in error.value.reply.detail
    assert rig.pushed.empty()


def test_a_bad_choice_is_invalid_and_names_the_valid_entries(rig: Rig) -> None:
    rig.request(MenuOpen())
    with pytest.raises(RequestError) as error:
        rig.request(MenuChoose(session_id="s1", entry="teleport"))
    assert error.value.code == ErrorCode.INVALID
    detail = error.value.reply.detail
    assert "'teleport'" in detail and "0:approach, 1:drop, 2:grasp, 3:move" in detail
    with pytest.raises(RequestError) as bad_id:
        rig.request(MenuOpen(session_id="a/b"))
    assert bad_id.value.code == ErrorCode.INVALID


def test_a_world_change_rebases_and_pushes_what_was_dropped(rig: Rig, problem: Problem) -> None:
    rig.request(MenuOpen())
    rig.request(MenuChoose(session_id="s1", entry="grasp"))
    rig.request(MenuChoose(session_id="s1", entry="with water"))
    for _ in range(3):
        rig.next_push()
    rig.kb.publish(KB_STATE, world(problem, 0))
    _, same_world = rig.next_push()
    assert same_world.revision == 0 and same_world.dropped == ()
    moved = State(
        f for f in problem.init if not (f.predicate == "position" and f.args[0] in ("cup1", "cup3"))
    )
    rig.kb.publish(KB_STATE, world(problem, 1, moved))
    key, view = rig.next_push()
    assert key.endswith("/goals/menu/s1")
    assert view.revision == 1 and view.stamp_ns == 100
    assert view.dropped == ("?t: a cup with water [cup1, cup3]",)
    rig.kb.publish(KB_STATE, world(problem, 1, moved))  # latched state sent again
    assert rig.request(MenuOpen(session_id="s1")) == view
    rig.next_push()
    assert rig.pushed.empty()


def test_states_of_another_world_are_refused(rig: Rig, problem: Problem) -> None:
    rig.request(MenuOpen())
    rig.next_push()
    rig.kb.publish(KB_STATE, world(problem, 3, domain="elsewhere"))
    objects = {**problem.all_objects(), "cup9": "cup"}
    rig.kb.publish(KB_STATE, world(problem, 4, objects=objects))
    rig.kb.publish(KB_STATE, world(problem, 5))
    assert rig.next_push()[1].revision == 5  # the first two were dropped


def test_catch_up_takes_the_kbs_state_unless_one_was_published(rig: Rig, problem: Problem) -> None:
    assert not rig.service.catch_up(timeout_s=0.1)  # no kb yet: the problem's state
    rig.kb.serve(KB_QUERY, lambda query, key: world(problem, 7))
    assert rig.service.catch_up()
    assert rig.request(MenuOpen()).revision == 7
    rig.kb.publish(KB_STATE, world(problem, 8))
    rig.next_push()
    assert rig.next_push()[1].revision == 8
    rig.service.catch_up()  # an answer after a published state is never newer
    assert rig.request(MenuOpen(session_id="s1")).revision == 8


def test_garbage_on_the_session_and_state_keys_changes_nothing(rig: Rig, problem: Problem) -> None:
    rig.request(MenuOpen())
    rig.next_push()
    session_key, state_key = rig.client.key(GOALS_SESSION), rig.client.key(KB_STATE)
    refused = 0
    for i, payload in enumerate(garbage_payloads(600, seed=11)):
        if i % 2:
            answer = rig.client.request_raw(session_key, payload, 2.0)
            assert answer is not None, "every request is answered"
            refused += not answer[0]
        else:
            rig.kb.put_raw(state_key, payload)
    assert refused == 300
    assert rig.goals_bus.malformed[state_key] == 300
    view = rig.request(MenuChoose(session_id="s1", entry="grasp"))
    assert view.revision == NO_REVISION and view.title.startswith("grasp")
