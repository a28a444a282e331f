"""The kb service over the in-memory bus: queries, updates, skills, observations, resume."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.camera import Pose
from schemas.errors import ErrorCode
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservation, ObjectObservations
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from schemas.world import KB_DELTA, KB_QUERY, KB_UPDATE, DeltaCause, Fact, StateQuery, StateUpdate
from services.kb.journal import Journal
from services.kb.knowledge import KnowledgeBase
from services.kb.regions import load_region_map
from services.kb.service import KbService, resume_run
from services.pddl import Domain, Problem
from services.runtime.bus import RequestError
from services.runtime.memory_bus import MemoryBus, MemoryNetwork
from tests.kb.conftest import REGIONS
from tests.support.garbage import garbage_payloads
from tests.support.waiting import wait_for

CUP_RIGHT = Fact(predicate="position", args=("cup1", "shelf-right"))


class Rig:
    def __init__(self, domain: Domain, problem: Problem, run_dir: Path) -> None:
        self.network = MemoryNetwork()
        self.kb_bus = MemoryBus(self.network, service="kb")
        self.client = MemoryBus(self.network, service="client")
        self.deltas: list = []
        self.client.subscribe(KB_DELTA, lambda delta, key: self.deltas.append(delta))
        self.journal = Journal(run_dir / "kb", snapshot_every=2)
        resumed = resume_run(KnowledgeBase(domain, problem), self.journal)
        self.service = KbService(
            self.kb_bus,
            resumed.kb,
            journal=self.journal,
            region_map=load_region_map(REGIONS),
            stamp_ns=resumed.stamp_ns,
        )
        self.service.start()

    def close(self) -> None:
        self.kb_bus.close()
        self.client.close()
        self.journal.close()


@pytest.fixture
def rig(domain: Domain, problem: Problem, tmp_path: Path) -> Iterator[Rig]:
    rig = Rig(domain, problem, tmp_path)
    yield rig
    rig.close()


def test_update_publishes_a_delta_and_query_sees_it(rig: Rig) -> None:
    delta = rig.client.request(KB_UPDATE, StateUpdate(add=(CUP_RIGHT,), source="test", stamp_ns=5))
    assert delta.revision == 1 and delta.cause == DeltaCause.UPDATE and not delta.expected
    assert delta.removed == (Fact(predicate="position", args=("cup1", "shelf-left")),)
    wait_for(lambda: rig.deltas, 2, "the published delta")
    assert rig.deltas == [delta]
    state = rig.client.request(KB_QUERY, StateQuery(predicate="position", args=("cup1",)))
    assert state.revision == 1 and state.facts == (CUP_RIGHT,)


def test_a_retried_update_publishes_the_latest_revision_again(rig: Rig) -> None:
    """A sender retries a change the kb made while its publications went nowhere (a kb
    stopped past the bus's lease): the retry changes nothing, and the revision goes out
    again, so a client that missed it catches up."""
    update = StateUpdate(add=(CUP_RIGHT,), source="test", stamp_ns=5)
    made = rig.client.request(KB_UPDATE, update)
    wait_for(lambda: len(rig.deltas) == 1, 2, "the published delta")
    again = rig.client.request(KB_UPDATE, update)
    assert again.revision == 1 and not again.added and not again.removed
    wait_for(lambda: len(rig.deltas) == 2, 2, "the delta published again")
    assert rig.deltas == [made, made]


@pytest.mark.parametrize(
    ("update", "code", "detail"),
    [
        (
            StateUpdate(add=(Fact(predicate="position", args=("cup7", "shelf-right")),)),
            ErrorCode.INVALID,
            "unknown object 'cup7'",
        ),
        (
            StateUpdate(add=(Fact(predicate="flying", args=("cup1",)),)),
            ErrorCode.INVALID,
            "unknown predicate or function 'flying'",
        ),
        (StateUpdate(add=(CUP_RIGHT,), base_revision=3), ErrorCode.CONFLICT, "stale update"),
    ],
)
def test_bad_updates_get_typed_errors_and_change_nothing(
    rig: Rig, update: StateUpdate, code: ErrorCode, detail: str
) -> None:
    with pytest.raises(RequestError) as error:
        rig.client.request(KB_UPDATE, update)
    assert error.value.code == code and detail in error.value.reply.detail
    assert rig.client.request(KB_QUERY, StateQuery()).revision == 0


def test_garbage_on_every_kb_key_changes_nothing(rig: Rig) -> None:
    requests = [rig.client.key(KB_UPDATE), rig.client.key(KB_QUERY)]
    inputs = [rig.client.key(PERCEPTION_OBJECTS), rig.client.key(SIM_SKILL_EVENTS)]
    rejected = 0
    for i, payload in enumerate(garbage_payloads(2_000, seed=7)):
        if i % 2:
            answer = rig.client.request_raw(requests[i // 2 % 2], payload, 2.0)
            assert answer is not None, "every request is answered"
            rejected += not answer[0]
        else:
            rig.client.put_raw(inputs[i // 2 % 2], payload)
    state = rig.client.request(KB_QUERY, StateQuery())
    assert state.revision == 0 and rig.deltas == []
    assert [rig.kb_bus.malformed[k] for k in inputs] == [500, 500]
    # `{}` is a valid (empty) query or update; everything else is refused.
    assert rejected == sum(rig.kb_bus.malformed[k] for k in requests) > 600


def test_updates_while_a_skill_runs_are_expected_if_it_predicts_them(rig: Rig) -> None:
    args = ("omnirob", "shelf-left", "pantry")
    started = SkillEvent(
        skill_id="k1", status=SkillStatus.STARTED, step=1, action="approach", args=args
    )
    rig.client.publish(SIM_SKILL_EVENTS, started)
    at_shelf = Fact(predicate="at", args=("omnirob", "shelf-left"))

    # The in-memory bus delivers to the kb in order: the event is handled first.
    delta = rig.client.request(
        KB_UPDATE, StateUpdate(add=(at_shelf,), cause=DeltaCause.SKILL, skill_id="k1")
    )
    assert delta.cause == DeltaCause.SKILL and delta.expected and delta.skill_id == "k1"
    moved = rig.client.request(KB_UPDATE, StateUpdate(add=(CUP_RIGHT,)))
    assert not moved.expected, "a person moving the cup is no effect of the approach"


def test_observations_move_the_cup_after_confirmation(rig: Rig) -> None:
    def frame(step: int, x: float) -> ObjectObservations:
        seen = ObjectObservation(
            object="cup1", marker_id=3, pose=Pose(position=(x, 0.2, 0.6)), position_sigma_m=0.002
        )
        return ObjectObservations(camera="front", step=step, objects=(seen,), stamp_ns=step * 10)

    for step in range(3):
        rig.client.publish(PERCEPTION_OBJECTS, frame(step, 1.3))
    wait_for(lambda: rig.deltas, 2, "the placement delta")
    (delta,) = rig.deltas
    assert delta.cause == DeltaCause.PERCEPTION and not delta.expected
    assert delta.added == (CUP_RIGHT,) and delta.stamp_ns == 20


def test_a_restarted_kb_resumes_at_the_same_revision(
    domain: Domain, problem: Problem, tmp_path: Path
) -> None:
    first = Rig(domain, problem, tmp_path)
    for target in ("shelf-right", "shelf-left", "dining-table"):
        first.client.request(
            KB_UPDATE, StateUpdate(add=(Fact(predicate="position", args=("cup1", target)),))
        )
    before = first.client.request(KB_QUERY, StateQuery())
    first.close()
    second = Rig(domain, problem, tmp_path)
    try:
        after = second.client.request(KB_QUERY, StateQuery())
        assert after.revision == before.revision == 3
        assert after.facts == before.facts
    finally:
        second.close()


def test_a_torn_journal_line_is_dropped_and_appends_stay_clean(
    domain: Domain, problem: Problem, tmp_path: Path
) -> None:
    first = Rig(domain, problem, tmp_path)
    first.client.request(KB_UPDATE, StateUpdate(add=(CUP_RIGHT,)))
    first.close()
    with (tmp_path / "kb" / "journal.jsonl").open("ab") as journal:
        journal.write(b'{"stamp_ns":0,"revision":2,"add')  # a crash mid-write
    second = Rig(domain, problem, tmp_path)
    try:
        assert second.client.request(KB_QUERY, StateQuery()).revision == 1
        second.client.request(
            KB_UPDATE, StateUpdate(add=(Fact(predicate="position", args=("cup1", "dining-table")),))
        )
    finally:
        second.close()
    third = Rig(domain, problem, tmp_path)
    try:
        assert third.client.request(KB_QUERY, StateQuery()).revision == 2
    finally:
        third.close()
