"""The kb service: the bus adapter of `KnowledgeBase` (queries, updates, observations,
skill events and the clock in; deltas and states out).

Rules:
- Write-ahead: a change is journalled before the state changes in memory and before its
  delta is published. A journal that cannot be written refuses the change
  (`ErrorCode.UNAVAILABLE`, so a writer that retries gets it in once the disk has room) and
  the kb goes on serving its last good revision, the one it resumes at after a restart.
- Errors are classified by their type (`services.kb.errors`), never by their text.
- Sim time: see `simtime`; an update stamped too far in the future is refused.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from dataclasses import dataclass

from schemas.clock import CLOCK, Clock
from schemas.errors import ErrorCode
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservations
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from schemas.world import (
    KB_DELTA,
    KB_QUERY,
    KB_STATE,
    KB_UPDATE,
    DeltaCause,
    StateQuery,
    StateUpdate,
    WorldDelta,
    WorldState,
)
from services.kb.errors import FutureStamp, JournalWriteError, KbError, StaleUpdate
from services.kb.journal import Journal, RunningSkillRecord
from services.kb.knowledge import KnowledgeBase, Proposal, RunningSkill
from services.kb.regions import PlacementTracker, RegionMap
from services.kb.sightings import Sightings
from services.kb.simtime import DEFAULT_MAX_LEAD_NS, SimTime
from services.pddl import Fact, State
from services.runtime.bus import Bus, ServiceError
from services.world.facts import from_wire, to_wire

log = logging.getLogger("refplan.kb")

UNKNOWN_BASE = "nowhere"  # the household domain's constant for a thing lost to the robot
ROBOT_PLACE = "at"  # the object fluent of the base a robot stands at
DEFAULT_UNSEEN_AFTER_S = 3.0


class KbService:
    def __init__(
        self,
        bus: Bus,
        kb: KnowledgeBase,
        *,
        journal: Journal | None = None,
        region_map: RegionMap | None = None,
        run_id: str = "",
        stamp_ns: int = 0,
        max_lead_ns: int = DEFAULT_MAX_LEAD_NS,
        unseen_after_ns: int = round(DEFAULT_UNSEEN_AFTER_S * 1e9),
        unknown_base: str = UNKNOWN_BASE,
    ) -> None:
        self.bus = bus
        self.kb = kb
        self.journal = journal
        self.run_id = run_id
        self.time = SimTime(stamp_ns=stamp_ns, max_lead_ns=max_lead_ns)
        self.tracker = PlacementTracker(region_map) if region_map else None
        self._last_delta: WorldDelta | None = None  # the latest committed change
        self.sightings = Sightings(unseen_after_ns)
        self.unknown_base = unknown_base
        if self.tracker is not None:
            self._seed_tracker()

    def start(self) -> None:
        self.bus.serve(KB_QUERY, self.on_query)
        self.bus.serve(KB_UPDATE, self.on_update)
        self.bus.subscribe(SIM_SKILL_EVENTS, self.on_skill_event)
        self.bus.subscribe(CLOCK, self.on_clock)
        if self.tracker is not None:
            self.bus.subscribe(PERCEPTION_OBJECTS, self.on_observations)
        self.bus.publish(KB_STATE, self.world_state())

    @property
    def stamp_ns(self) -> int:
        return self.time.stamp_ns

    # -- views ---------------------------------------------------------------------------
    def world_state(self, facts: list[Fact] | None = None) -> WorldState:
        return WorldState(
            stamp_ns=self.stamp_ns,
            revision=self.kb.revision,
            domain=self.kb.domain.name,
            problem=self.kb.problem.name,
            objects=dict(sorted(self.kb.problem.all_objects().items())),
            facts=to_wire(sorted(self.kb.state) if facts is None else facts),
            run_id=self.run_id,
        )

    # -- inputs --------------------------------------------------------------------------
    def on_query(self, query: StateQuery, _key: str) -> WorldState:
        if not query.predicate:
            return self.world_state()
        try:
            return self.world_state(self.kb.matching(query.predicate, tuple(query.args)))
        except KbError as error:
            raise ServiceError(error_code(error), str(error)) from None

    def on_update(self, update: StateUpdate, _key: str) -> WorldDelta:
        try:
            stamp_ns = self.time.check(update.stamp_ns, f"update from {update.source!r}")
            proposal = self.kb.propose(
                from_wire(update.add), from_wire(update.remove), base_revision=update.base_revision
            )
            if proposal is None:
                self.time.follow(stamp_ns)
                self._publish_again()
                return WorldDelta(
                    stamp_ns=stamp_ns,
                    revision=self.kb.revision,
                    cause=update.cause,
                    source=update.source,
                    run_id=self.run_id,
                )
            return self._commit(proposal, stamp_ns, update.cause, update.source)
        except KbError as error:
            raise ServiceError(error_code(error), str(error)) from None

    def on_clock(self, clock: Clock, _key: str) -> None:
        self.time.follow(clock.stamp_ns)

    def on_skill_event(self, event: SkillEvent, _key: str) -> None:
        """Track the running skill, so the changes it makes are judged expected (also
        after a restart: the running skill is journalled). Its effects themselves arrive as
        updates from whoever runs the skill."""
        self.time.follow(event.stamp_ns)
        try:
            match event.status:
                case SkillStatus.STARTED:
                    self.kb.skill_started(event.skill_id, event.action, tuple(event.args))
                case SkillStatus.SUCCEEDED | SkillStatus.FAILED:
                    self.kb.skill_ended(event.skill_id)
        except KbError as error:
            log.warning("ignoring skill event %s: %s", event.skill_id, error)
            return
        if self.journal is not None:
            self.journal.save_running(_running_record(self.kb.running))

    def on_observations(self, frame: ObjectObservations, _key: str) -> None:
        """Placements from what a frame showed, and losses from what it should have
        shown (services/kb/regions.py, services/kb/sightings.py)."""
        assert self.tracker is not None
        try:
            stamp_ns = self.time.check(frame.stamp_ns, f"observations of camera {frame.camera!r}")
        except FutureStamp as error:
            log.warning("ignoring observations: %s", error)
            return
        self.time.follow(stamp_ns)
        region_map = self.tracker.region_map
        fluent = region_map.fluent
        shown: set[str] = set()
        for observation in frame.objects:
            obj = observation.object
            if obj not in self.kb.problem.all_objects():
                log.warning(
                    "observation of unknown object %r (marker %d) ignored",
                    obj,
                    observation.marker_id,
                )
                continue
            shown.add(obj)
            place = self.kb.state.value(fluent, (obj,))
            point = observation.pose.position
            placed = region_map.region_of(place) if place else None
            inside = placed is not None and placed.contains(point, region_map.margin_m)
            self.sightings.seen(obj, place if inside else None)
            if not self._placeable(place):
                continue  # carried or held: its place is the holder, not what the camera sees
            expected = self.sightings.expectations.get(obj)
            region = region_map.region_of(expected.base) if expected else None
            if region is not None and region.contains(point, region_map.margin_m):
                confirmed = self.sightings.confirm(obj, region_map.confirm_frames)
                if confirmed is not None:
                    log.info("perception confirms %s", confirmed.describe())
            elif expected is not None and region_map.entered(point) is None:
                self._astray(obj, point, frame.camera)
            base = self.tracker.observe(obj, point)
            if base is None:
                continue
            contradicted = self.sightings.contradicted(obj)
            source = "perception" + (
                f": contradicts {contradicted.describe()}" if contradicted else ""
            )
            if not self._apply([Fact(fluent, (obj, base))], [], DeltaCause.PERCEPTION, source):
                # Not made: the tracker must confirm the move again, not believe it made.
                self.tracker.believe(obj, place)
        self._missed(frame, shown, stamp_ns)

    def _astray(self, obj: str, point: tuple[float, float, float], camera: str) -> None:
        """`obj`, expected on a base by a skill, seen in no region: the skill's placement
        is contradicted once `confirm_frames` frames in a row say so."""
        assert self.tracker is not None
        region_map = self.tracker.region_map
        wrong = self.sightings.astray(obj, region_map.confirm_frames)
        if wrong is None:
            return
        where = ", ".join(f"{v:.2f}" for v in point)
        source = (
            f"perception: {obj} seen on no furniture ({where}) by camera {camera!r} in "
            f"{wrong.astray} frames; contradicts {wrong.describe()}"
        )
        self._apply(
            [Fact(region_map.fluent, (obj, self.unknown_base))], [], DeltaCause.PERCEPTION, source
        )

    def _placeable(self, place: str | None) -> bool:
        """Whether perception may place an object the kb has at `place`: on a region's
        base, lost, or nowhere yet; never one held by a robot, a human or a vase."""
        assert self.tracker is not None
        return (
            place is None
            or place == self.unknown_base
            or self.tracker.region_map.region_of(place) is not None
        )

    def _missed(self, frame: ObjectObservations, shown: set[str], stamp_ns: int) -> None:
        assert self.tracker is not None
        fluent = self.tracker.region_map.fluent
        in_view = set(frame.in_view)
        running = self.kb.running
        guarded = {f.args[-1] for f in self.kb.state.facts_of(ROBOT_PLACE)} | {
            f.args[-1] for f in (running.adds if running else ()) if f.predicate == ROBOT_PLACE
        }
        involved = (
            {a for f in (*running.adds, *running.deletes) for a in f.args} if running else set()
        )
        for fact in sorted(self.kb.state.facts_of(fluent)):
            obj, base = fact.args[0], fact.args[-1]
            if obj in shown or base not in in_view or base in guarded or obj in involved:
                continue
            if not self.sightings.missed(obj, base, stamp_ns):
                continue
            since_s = (stamp_ns - self.sightings.missed_since[obj]) / 1e9
            contradicted = self.sightings.contradicted(obj)
            source = (
                f"perception: {obj} not seen on {base} for {since_s:g} s of sim time "
                f"(camera {frame.camera!r} sees all of {base})"
                + (f"; contradicts {contradicted.describe()}" if contradicted else "")
            )
            self._apply([Fact(fluent, (obj, self.unknown_base))], [], DeltaCause.PERCEPTION, source)

    # -- outputs -------------------------------------------------------------------------
    def _apply(
        self, add: Iterable[Fact], remove: Iterable[Fact], cause: DeltaCause, source: str
    ) -> bool:
        """Make a change of the kb's own inputs; whether the state now holds it."""
        try:
            proposal = self.kb.propose(add, remove)
            if proposal is not None:
                self._commit(proposal, self.stamp_ns, cause, source)
        except KbError as error:
            log.warning("%s change rejected: %s", cause.value, error)
            return False
        return True

    def _commit(
        self, proposal: Proposal, stamp_ns: int, cause: DeltaCause, source: str
    ) -> WorldDelta:
        """Journal, then change the state, then publish; raises JournalWriteError with
        nothing changed if the journal cannot be written."""
        change = proposal.change
        delta = WorldDelta(
            stamp_ns=stamp_ns,
            revision=change.revision,
            added=to_wire(change.added),
            removed=to_wire(change.removed),
            cause=cause,
            expected=change.expected,
            skill_id=change.skill_id,
            source=source,
            run_id=self.run_id,
        )
        if self.journal is not None:
            try:
                self.journal.append(delta)
            except JournalWriteError as error:
                log.error("refusing a %s change: %s", cause.value, error)
                raise
        self.kb.commit(proposal)
        self.time.follow(stamp_ns)
        state = self.world_state()
        if self.journal is not None:
            self.journal.snapshot(state)
        if self.tracker is not None:
            self._seed_tracker(change.added)
            self._expect(change.added, cause, change.skill_id)
        self.bus.publish(KB_DELTA, delta)
        self.bus.publish(KB_STATE, state)
        self._last_delta = delta
        return delta

    def _publish_again(self) -> None:
        """The latest revision, once more. An update that changes nothing is most often a
        sender's retry of one the kb already made without the sender hearing back: a kb
        stopped past the bus's lease makes it as it resumes, while its session is being
        re-established, and those publications reach no one. Clients skip a revision they
        have (services/world/mirror.py), so the repeat is harmless."""
        if self._last_delta is not None:
            self.bus.publish(KB_DELTA, self._last_delta)
        self.bus.publish(KB_STATE, self.world_state())

    def _expect(self, added: frozenset[Fact], cause: DeltaCause, skill_id: str) -> None:
        """A new placement resets its misses; a skill's becomes an expectation."""
        assert self.tracker is not None
        region_map = self.tracker.region_map
        for fact in added:
            if fact.predicate != region_map.fluent:
                continue
            obj, base = fact.args[0], fact.args[-1]
            self.sightings.forget(obj)
            self.sightings.expectations.pop(obj, None)
            if cause is DeltaCause.SKILL and region_map.region_of(base) is not None:
                self.sightings.expect(obj, base, skill_id)

    def _seed_tracker(self, facts: frozenset[Fact] | None = None) -> None:
        """Tell the tracker where the kb now places objects (all, or those in `facts`)."""
        assert self.tracker is not None
        fluent = self.tracker.region_map.fluent
        for fact in self.kb.state.facts_of(fluent) if facts is None else facts:
            if fact.predicate == fluent:
                self.tracker.believe(fact.args[0], fact.args[-1])


def error_code(error: KbError) -> ErrorCode:
    """The reply code of a refusal, by its kind."""
    match error:
        case StaleUpdate():
            return ErrorCode.CONFLICT
        case JournalWriteError():
            return ErrorCode.UNAVAILABLE
        case _:
            return ErrorCode.INVALID


def _running_record(running: RunningSkill | None) -> RunningSkillRecord | None:
    if running is None:
        return None
    return RunningSkillRecord(
        skill_id=running.skill_id,
        adds=to_wire(sorted(running.adds)),
        deletes=to_wire(sorted(running.deletes)),
    )


@dataclass(frozen=True)
class Resumed:
    """What a restarted kb starts from: its knowledge and the sim time it had reached."""

    kb: KnowledgeBase
    stamp_ns: int


def resume_run(kb: KnowledgeBase, journal: Journal) -> Resumed:
    """The knowledge base as the journal left it (unchanged if the journal is empty): its
    state, revision, sim time and the running skill's expected effects."""
    snapshot, deltas = journal.load()
    state, revision, stamp_ns = kb.state, kb.revision, 0
    if snapshot is not None:
        state, revision = State(from_wire(snapshot.facts)), snapshot.revision
        stamp_ns = snapshot.stamp_ns
    for delta in deltas:
        if delta.revision != revision + 1:
            raise KbError(
                f"{journal.folder}: journal jumps from revision {revision} to {delta.revision}"
            )
        state = state.apply(from_wire(delta.added), from_wire(delta.removed))
        revision, stamp_ns = delta.revision, max(stamp_ns, delta.stamp_ns)
    resumed = KnowledgeBase(kb.domain, kb.problem, state=state, revision=revision)
    running = journal.load_running()
    if running is not None:
        resumed.running = RunningSkill(
            skill_id=running.skill_id,
            adds=frozenset(from_wire(running.adds)),
            deletes=frozenset(from_wire(running.deletes)),
        )
    return Resumed(kb=resumed, stamp_ns=stamp_ns)


def resume(kb: KnowledgeBase, journal: Journal) -> KnowledgeBase:
    """`resume_run` without the sim time."""
    return resume_run(kb, journal).kb
