"""The kb under faults and forbidden input: a full disk, a kb restart mid-skill, stamps
from the future, states the domain's meaning forbids."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest

from schemas.clock import CLOCK, Clock
from schemas.errors import ErrorCode
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from schemas.world import KB_QUERY, KB_UPDATE, DeltaCause, Fact, StateQuery, StateUpdate
from schemas.world import WorldDelta as WireDelta
from services.kb.errors import (
    ForbiddenChange,
    InvalidFact,
    JournalWriteError,
    KbError,
    StaleUpdate,
)
from services.kb.service import error_code
from services.pddl import Domain, Problem
from services.runtime.bus import RequestError
from tests.kb.test_service import Rig
from tests.kb.tiny_disk import TinyDisk
from tests.support.waiting import wait_for

NS_PER_S = 1_000_000_000
PLACES = ("shelf-right", "dining-table", "shelf-left")


def move_cup(to: str, stamp_ns: int = 0) -> StateUpdate:
    return StateUpdate(
        add=(Fact(predicate="position", args=("cup1", to)),), source="test", stamp_ns=stamp_ns
    )


@pytest.fixture
def rig(domain: Domain, problem: Problem, tmp_path: Path) -> Iterator[Rig]:
    rig = Rig(domain, problem, tmp_path)
    yield rig
    rig.close()


def test_a_full_disk_refuses_the_update_and_keeps_the_last_good_revision(
    domain: Domain, problem: Problem, tiny_disk: TinyDisk
) -> None:
    rig = Rig(domain, problem, tiny_disk.path)
    try:
        rig.client.request(KB_UPDATE, move_cup("shelf-right"))
        tiny_disk.fill()
        # The journal's last page may still take a few lines: write until one is refused.
        refused: RequestError | None = None
        for attempt in range(200):
            update = move_cup(PLACES[attempt % 3])
            try:
                rig.client.request(KB_UPDATE, update)
            except RequestError as error:
                refused = error
                break
        assert refused is not None, "a full disk refuses an update"
        assert refused.code == ErrorCode.UNAVAILABLE
        assert "cannot journal revision" in refused.reply.detail
        assert "No space left on device" in refused.reply.detail
        good = rig.client.request(KB_QUERY, StateQuery())
        # (a move to where the cup already is publishes the latest revision again)
        published = lambda: sorted({d.revision for d in rig.deltas})  # noqa: E731
        every = list(range(1, good.revision + 1))
        wait_for(lambda: published() == every, 2, "every accepted delta published")
        assert all(d.revision <= good.revision for d in rig.deltas), "none refused published"
        assert rig.service.kb.revision == good.revision, "nothing changed in memory"
        tiny_disk.free()
        resumed = rig.client.request(KB_UPDATE, update)  # the writer retries
        assert resumed.revision == good.revision + 1, "writes go on once there is room"
        last = rig.client.request(KB_QUERY, StateQuery())
    finally:
        rig.close()
    journal = (tiny_disk.path / "kb" / "journal.jsonl").read_bytes().splitlines()
    revisions = [msgspec.json.decode(line, type=WireDelta).revision for line in journal]
    assert revisions == list(range(1, last.revision + 1)), "no torn or merged line"
    restarted = Rig(domain, problem, tiny_disk.path)
    try:
        after = restarted.client.request(KB_QUERY, StateQuery())
        assert (after.revision, after.facts) == (last.revision, last.facts)
    finally:
        restarted.close()


def test_a_failed_journal_write_never_changes_the_state(rig: Rig) -> None:
    """The write error injected at the file layer: the journal's file refuses writes."""

    class RefusingFile:
        def write(self, data: bytes) -> int:
            raise OSError(28, "No space left on device")

        def fileno(self) -> int:
            return real.fileno()

    real = rig.journal._file
    rig.journal._file = RefusingFile()  # type: ignore[assignment]
    with pytest.raises(RequestError) as error:
        rig.client.request(KB_UPDATE, move_cup("shelf-right"))
    assert error.value.code == ErrorCode.UNAVAILABLE
    assert rig.client.request(KB_QUERY, StateQuery()).revision == 0
    rig.journal._file = real
    assert rig.client.request(KB_UPDATE, move_cup("shelf-right")).revision == 1


def test_a_restarted_kb_still_expects_the_running_skills_effects(
    domain: Domain, problem: Problem, tmp_path: Path
) -> None:
    first = Rig(domain, problem, tmp_path)
    args = ("omnirob", "shelf-left", "pantry")
    first.client.publish(
        SIM_SKILL_EVENTS,
        SkillEvent(skill_id="k1", status=SkillStatus.STARTED, step=1, action="approach", args=args),
    )
    first.client.request(KB_QUERY, StateQuery())  # in order: the event has been handled
    first.close()  # the kb dies mid-skill
    second = Rig(domain, problem, tmp_path)
    try:
        at_shelf = Fact(predicate="at", args=("omnirob", "shelf-left"))
        delta = second.client.request(
            KB_UPDATE, StateUpdate(add=(at_shelf,), cause=DeltaCause.SKILL, skill_id="k1")
        )
        assert delta.expected and delta.skill_id == "k1"
        second.client.publish(
            SIM_SKILL_EVENTS,
            SkillEvent(skill_id="k1", status=SkillStatus.SUCCEEDED, step=5, action="approach"),
        )
        moved = second.client.request(KB_UPDATE, move_cup("shelf-right"))
        assert not moved.expected, "the skill ended: later changes are not its effects"
    finally:
        second.close()
    assert not (tmp_path / "kb" / "running.json").exists()


def test_a_stamp_from_the_future_is_refused_and_never_sets_the_time(rig: Rig) -> None:
    with pytest.raises(RequestError) as error:
        rig.client.request(KB_UPDATE, move_cup("shelf-right", stamp_ns=9 * 10**18))
    assert error.value.code == ErrorCode.INVALID
    assert "stamp_ns 9000000000000000000 lies" in error.value.reply.detail
    assert rig.client.request(KB_QUERY, StateQuery()).revision == 0
    rig.client.publish(CLOCK, Clock(stamp_ns=100 * NS_PER_S, step=100, dt_ns=NS_PER_S))
    delta = rig.client.request(KB_UPDATE, move_cup("shelf-right", stamp_ns=101 * NS_PER_S))
    assert delta.stamp_ns == 101 * NS_PER_S, "the clock moved the time the kb knows"
    later = rig.client.request(KB_UPDATE, move_cup("shelf-left"))
    assert later.stamp_ns == 101 * NS_PER_S


def test_a_restarted_kb_keeps_its_sim_time(
    domain: Domain, problem: Problem, tmp_path: Path
) -> None:
    first = Rig(domain, problem, tmp_path)
    first.client.publish(CLOCK, Clock(stamp_ns=500 * NS_PER_S, step=500, dt_ns=NS_PER_S))
    first.client.request(KB_UPDATE, move_cup("shelf-right", stamp_ns=500 * NS_PER_S))
    first.close()
    second = Rig(domain, problem, tmp_path)
    try:
        assert second.service.stamp_ns == 500 * NS_PER_S
    finally:
        second.close()


@pytest.mark.parametrize(
    ("update", "detail"),
    [
        (
            StateUpdate(add=(Fact(predicate="connected", args=("pantry", "pantry")),)),
            "adding (connected pantry pantry): 'connected' is static",
        ),
        (
            StateUpdate(remove=(Fact(predicate="connected", args=("kitchen", "pantry")),)),
            "removing (connected kitchen pantry): 'connected' is static",
        ),
        (
            StateUpdate(remove=(Fact(predicate="position", args=("cup1", "shelf-left")),)),
            "leaves (position cup1) without a value",
        ),
        (
            StateUpdate(add=(Fact(predicate="position", args=("cup1", "kitchen")),)),
            "argument 2 'kitchen' is a room, not a base",
        ),
        (
            StateUpdate(add=(Fact(predicate="colored", args=("cup1", "red")),), base_revision=0),
            "",  # a static fact re-asserted as it is changes nothing and is no error
        ),
    ],
)
def test_states_the_domain_forbids_are_refused_naming_the_fact(
    rig: Rig, update: StateUpdate, detail: str
) -> None:
    if not detail:
        assert rig.client.request(KB_UPDATE, update).revision == 0
        return
    with pytest.raises(RequestError) as error:
        rig.client.request(KB_UPDATE, update)
    assert error.value.code == ErrorCode.INVALID and detail in error.value.reply.detail
    assert rig.client.request(KB_QUERY, StateQuery()).revision == 0


@pytest.mark.parametrize(
    ("error", "code"),
    [
        (StaleUpdate("based on revision 3"), ErrorCode.CONFLICT),
        (InvalidFact("stale update: the text says so, the type does not"), ErrorCode.INVALID),
        (ForbiddenChange("static"), ErrorCode.INVALID),
        (JournalWriteError("disk full"), ErrorCode.UNAVAILABLE),
    ],
)
def test_errors_are_classified_by_their_type(error: KbError, code: ErrorCode) -> None:
    assert error_code(error) == code
