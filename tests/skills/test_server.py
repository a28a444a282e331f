"""The skill server's outbox over the in-memory bus, with a kb test double: a skill's
effects are offered to the kb until it answers or the skill's deadline passes; the
SUCCEEDED event follows the kb's acknowledgement; a kb that refuses fails the skill."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import pytest

from schemas.errors import ErrorCode
from schemas.skills import SIM_SKILL, SIM_SKILL_EVENTS, SkillCall, SkillEvent, SkillStatus
from schemas.world import KB_UPDATE, DeltaCause, StateUpdate, WorldDelta
from services.runtime.bus import RequestError, ServiceError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.skills.symbolic import SymbolicRobot
from services.world.robot_server import RobotServer
from tests.executor.loop import FETCH
from tests.support.waiting import wait_for

DT_NS = 1_000_000  # 1 ms of sim time per step
APPROACH = SkillCall(
    skill_id="s/1",
    action="approach",
    args=("omnirob", "shelf-left", "pantry"),
    deadline_ns=50 * DT_NS,
)


class Rig:
    def __init__(self) -> None:
        self.network = MemoryNetwork()
        self.skills = MemoryBus(self.network, service="skills")
        self.kb = MemoryBus(self.network, service="kb")
        self.client = MemoryBus(self.network, service="client")
        self.server = RobotServer(self.skills, SymbolicRobot(FETCH, {"*": 2}), dt_ns=DT_NS)
        self.server.start()
        self.events: list[SkillEvent] = []
        self.updates: list[StateUpdate] = []
        self.lock = threading.Lock()
        self.client.subscribe(SIM_SKILL_EVENTS, self._on_event)

    def _on_event(self, event: SkillEvent, _key: str) -> None:
        with self.lock:
            self.events.append(event)

    def serve_kb(self, refuse: bool = False) -> None:
        def on_update(update: StateUpdate, _key: str) -> WorldDelta:
            if refuse:
                raise ServiceError(ErrorCode.INVALID, "unknown object 'cup9'")
            with self.lock:
                self.updates.append(update)
            return WorldDelta(revision=1, cause=DeltaCause.SKILL, skill_id=update.skill_id)

        self.kb.serve(KB_UPDATE, on_update)

    def ticks(self, count: int) -> None:
        for _ in range(count):
            done = threading.Event()
            self.skills.dispatcher.submit(lambda done=done: (self.server.tick(), done.set()))  # type: ignore[misc]
            assert done.wait(10)

    def statuses(self) -> list[SkillStatus]:
        with self.lock:
            return [e.status for e in self.events]

    def close(self) -> None:
        for bus in (self.client, self.kb, self.skills):
            bus.close()


@pytest.fixture
def rig() -> Iterator[Rig]:
    rig = Rig()
    try:
        yield rig
    finally:
        rig.close()


def test_effects_wait_for_a_missing_kb_and_the_skill_fails_at_its_deadline(rig: Rig) -> None:
    rig.client.request(SIM_SKILL, APPROACH)
    rig.ticks(5)  # the approach ended at step 2; no kb serves updates
    assert rig.statuses() == [SkillStatus.STARTED], "no SUCCEEDED before the kb took the effects"
    with pytest.raises(RequestError) as busy:
        rig.client.request(SIM_SKILL, APPROACH)
    assert busy.value.code is ErrorCode.CONFLICT
    assert "busy delivering the effects of skill 's/1'" in busy.value.reply.detail
    rig.ticks(50)  # past the call's deadline (step 50)
    wait_for(lambda: len(rig.statuses()) == 2, 5, "the skill's end")
    failed = rig.events[-1]
    assert failed.status is SkillStatus.FAILED
    assert failed.reason == (
        "(approach omnirob shelf-left pantry): the kb did not confirm its effects by the "
        "skill's deadline (0.05 s of sim time)"
    )
    assert failed.step == 51


def test_effects_reach_a_kb_that_comes_back_before_the_succeeded_event(rig: Rig) -> None:
    rig.client.request(SIM_SKILL, APPROACH)
    rig.ticks(10)
    assert rig.statuses() == [SkillStatus.STARTED]
    rig.serve_kb()
    wait_for(lambda: len(rig.statuses()) == 2, 5, "the skill's end")
    assert rig.statuses() == [SkillStatus.STARTED, SkillStatus.SUCCEEDED]
    (update,) = rig.updates[:1]
    assert update.skill_id == "s/1" and update.cause is DeltaCause.SKILL


def test_a_kb_that_refuses_the_effects_fails_the_skill_saying_why(rig: Rig) -> None:
    rig.serve_kb(refuse=True)
    rig.client.request(SIM_SKILL, APPROACH)
    rig.ticks(3)
    wait_for(lambda: len(rig.statuses()) == 2, 5, "the skill's end")
    assert rig.events[-1].status is SkillStatus.FAILED
    assert rig.events[-1].reason == (
        "(approach omnirob shelf-left pantry): the kb refused its effects: unknown object 'cup9'"
    )
