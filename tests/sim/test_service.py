"""The simulation's bus adapter over the in-memory bus with a kb test double (the SAPIEN
world is real; it renders nothing): inputs are journalled and published before the reply
leaves; a physical success sends its action's effects to the kb before its SUCCEEDED
event; a disturbance's change reaches the kb as the facts the world now shows; a
restarted simulation re-simulates its journal and stands where its predecessor stood."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest

from schemas.disturb import SIM_DISTURB, Disturbance, MoveObject, RemoveObject
from schemas.sim import SIM_INPUT, SIM_TRUTH, SimInput, SimTruth
from schemas.skills import SIM_SKILL, SIM_SKILL_EVENTS, SkillCall, SkillEvent, SkillStatus
from schemas.world import KB_UPDATE, DeltaCause, StateUpdate, WorldDelta
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from services.sim.engine import Simulation
from services.sim.robot import SimRobot
from services.sim.service import SimService
from services.sim.truth import truth
from services.sim.world import build_world
from services.world.robot_journal import RobotJournal
from services.world.scene import load_scene
from tests.sim.support import FETCH_CUP, ROBOT
from tests.support.waiting import wait_for

pytestmark = pytest.mark.integration
APPROACH = SkillCall(skill_id="s/1", action="approach", args=(ROBOT, "shelf-left", "pantry"))


class Rig:
    def __init__(self, run_dir: Path) -> None:
        self.network = MemoryNetwork()
        self.bus = MemoryBus(self.network, service="sim")
        self.kb = MemoryBus(self.network, service="kb")
        self.client = MemoryBus(self.network, service="client")
        self.journal = RobotJournal(run_dir / "sim")
        self.robot = SimRobot(Simulation(build_world(load_scene(FETCH_CUP))))
        self.service = SimService(self.bus, self.robot, rig=None, journal=self.journal)
        self.lock = threading.Lock()
        self.events: list[SkillEvent] = []
        self.inputs: list[SimInput] = []
        self.truth: list[SimTruth] = []
        self.updates: list[StateUpdate] = []
        self.kb.serve(KB_UPDATE, self._on_update)
        for topic, into in ((SIM_SKILL_EVENTS, self.events), (SIM_INPUT, self.inputs)):
            self.client.subscribe(topic, lambda m, _k, into=into: self._add(into, m))  # type: ignore[misc]
        self.client.subscribe(SIM_TRUTH, lambda m, _k: self._add(self.truth, m))
        self.service.start()

    def _add(self, into: list[object], message: object) -> None:
        with self.lock:
            into.append(message)

    def _on_update(self, update: StateUpdate, _key: str) -> WorldDelta:
        self._add(self.updates, update)  # type: ignore[arg-type]
        return WorldDelta(revision=len(self.updates), cause=update.cause)

    def ticks_until(self, condition: object, limit: int = 4000) -> None:
        for _ in range(limit):
            done = threading.Event()
            self.bus.dispatcher.submit(lambda done=done: (self.service.tick(), done.set()))  # type: ignore[misc]
            assert done.wait(10)
            if callable(condition) and condition():
                return
        raise AssertionError(f"not within {limit} steps")

    def ended(self, skill_id: str) -> SkillEvent | None:
        with self.lock:
            return next(
                (
                    e
                    for e in self.events
                    if e.skill_id == skill_id
                    and e.status in (SkillStatus.SUCCEEDED, SkillStatus.FAILED)
                ),
                None,
            )

    def close(self) -> None:
        for bus in (self.client, self.kb, self.bus):
            bus.close()
        self.journal.close()


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Rig]:
    rig = Rig(tmp_path_factory.mktemp("sim-run"))
    try:
        yield rig
    finally:
        rig.close()


def journalled(rig: Rig) -> list[SimInput]:
    return [
        msgspec.convert(record["input"], SimInput)
        for line in rig.journal.path.read_bytes().splitlines()
        if (record := msgspec.json.decode(line))["type"] == "InputTaken"
    ]


def test_an_input_is_journalled_and_published_before_its_reply(rig: Rig) -> None:
    accepted = rig.client.request(SIM_SKILL, APPROACH)
    assert [i.call for i in journalled(rig)] == [APPROACH]
    wait_for(lambda: rig.inputs, 5, "the input on sim/input")
    assert rig.inputs[0].step == accepted.step and rig.inputs[0].seq == 0


def test_a_physical_success_sends_its_effects_before_its_event(rig: Rig) -> None:
    rig.ticks_until(lambda: rig.ended("s/1"))
    ended = rig.ended("s/1")
    assert ended is not None and ended.status is SkillStatus.SUCCEEDED, ended
    (update,) = rig.updates
    assert update.cause is DeltaCause.SKILL and update.skill_id == "s/1"
    assert [(f.predicate, f.args) for f in update.add] == [("at", (ROBOT, "shelf-left"))]
    assert {t.step % 50 for t in rig.truth} == {0}  # at the scene cameras' frame steps


def test_a_disturbance_reaches_the_kb_as_the_facts_the_world_shows(rig: Rig) -> None:
    moved = Disturbance(disturbance_id="d1", change=MoveObject(object="cup1", to="shelf-right"))
    rig.client.request(SIM_DISTURB, moved)
    rig.ticks_until(lambda: len(rig.updates) == 2)
    assert [(f.predicate, f.args) for f in rig.updates[1].add] == [
        ("position", ("cup1", "shelf-right"))
    ]
    # A removed object is lost to the robot: its position becomes `nowhere` (a fluent
    # always has a value; the real kb refuses an update that leaves it without one).
    rig.client.request(
        SIM_DISTURB, Disturbance(disturbance_id="d2", change=RemoveObject(object="cup1"))
    )
    rig.ticks_until(lambda: len(rig.updates) == 3)
    gone = rig.updates[2]
    assert not gone.remove and [(f.predicate, f.args) for f in gone.add] == [
        ("position", ("cup1", "nowhere"))
    ]


def test_a_restarted_simulation_stands_where_its_predecessor_stood(rig: Rig) -> None:
    drive = SkillCall(skill_id="s/2", action="approach", args=(ROBOT, "shelf-right", "pantry"))
    rig.client.request(SIM_SKILL, drive)
    rig.ticks_until(lambda: rig.robot.step % 7 == 0)  # mid-drive
    reader = RobotJournal(rig.journal.path.parent)
    memory = reader.load()
    reader.close()
    fresh = SimRobot(Simulation(build_world(load_scene(FETCH_CUP))))
    fresh.resume(memory)
    assert fresh.step == memory.step > rig.robot.step
    assert fresh.sim.running is None  # the skill running then was stopped
    cancel = fresh.sim.inputs[-1]
    assert cancel.cancel == "s/2" and cancel.step == memory.step
    # The predecessor, stopped at the same step, is in the same state to the bit.
    rig.ticks_until(lambda: rig.robot.step == memory.step)
    rig.robot.sim.cancel("s/2")
    assert msgspec.json.encode(truth(fresh.sim.world)) == msgspec.json.encode(
        truth(rig.robot.sim.world)
    )
