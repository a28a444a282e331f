"""The kb service: the bus adapter of `KnowledgeBase` (queries, updates, observations,
skill events in; deltas and states out)."""

from __future__ import annotations

import logging
from collections.abc import Iterable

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
from services.kb.journal import Journal
from services.kb.knowledge import Change, KbError, KnowledgeBase
from services.kb.regions import PlacementTracker, RegionMap
from services.pddl import Fact, State
from services.runtime.bus import Bus, ServiceError
from services.world.facts import from_wire, to_wire

log = logging.getLogger("refplan.kb")


class KbService:
    def __init__(
        self,
        bus: Bus,
        kb: KnowledgeBase,
        *,
        journal: Journal | None = None,
        region_map: RegionMap | None = None,
        run_id: str = "",
    ) -> None:
        self.bus = bus
        self.kb = kb
        self.journal = journal
        self.run_id = run_id
        self.stamp_ns = 0
        self.tracker = PlacementTracker(region_map) if region_map else None
        if self.tracker is not None:
            self._seed_tracker()

    def start(self) -> None:
        self.bus.serve(KB_QUERY, self.on_query)
        self.bus.serve(KB_UPDATE, self.on_update)
        self.bus.subscribe(SIM_SKILL_EVENTS, self.on_skill_event)
        if self.tracker is not None:
            self.bus.subscribe(PERCEPTION_OBJECTS, self.on_observations)
        self.bus.publish(KB_STATE, self.world_state())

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
            raise ServiceError(ErrorCode.INVALID, str(error)) from None

    def on_update(self, update: StateUpdate, _key: str) -> WorldDelta:
        self.stamp_ns = max(self.stamp_ns, update.stamp_ns)
        try:
            change = self.kb.apply(
                from_wire(update.add), from_wire(update.remove), base_revision=update.base_revision
            )
        except KbError as error:
            code = ErrorCode.CONFLICT if "stale update" in str(error) else ErrorCode.INVALID
            raise ServiceError(code, str(error)) from None
        if change is None:
            return WorldDelta(
                stamp_ns=self.stamp_ns,
                revision=self.kb.revision,
                cause=update.cause,
                source=update.source,
                run_id=self.run_id,
            )
        return self._publish(change, update.cause, update.source)

    def on_skill_event(self, event: SkillEvent, _key: str) -> None:
        """Track the running skill, so the changes it makes are judged expected. Its
        effects themselves arrive as updates from whoever runs the skill."""
        self.stamp_ns = max(self.stamp_ns, event.stamp_ns)
        try:
            match event.status:
                case SkillStatus.STARTED:
                    self.kb.skill_started(event.skill_id, event.action, tuple(event.args))
                case SkillStatus.SUCCEEDED | SkillStatus.FAILED:
                    self.kb.skill_ended(event.skill_id)
        except KbError as error:
            log.warning("ignoring skill event %s: %s", event.skill_id, error)

    def on_observations(self, frame: ObjectObservations, _key: str) -> None:
        assert self.tracker is not None
        self.stamp_ns = max(self.stamp_ns, frame.stamp_ns)
        fluent = self.tracker.region_map.fluent
        for observation in frame.objects:
            if observation.object not in self.kb.problem.all_objects():
                log.warning(
                    "observation of unknown object %r (marker %d) ignored",
                    observation.object,
                    observation.marker_id,
                )
                continue
            held = self.kb.state.value(fluent, (observation.object,))
            if held is not None and self.tracker.region_map.region_of(held) is None:
                continue  # carried or held: its place is the holder, not what the camera sees
            base = self.tracker.observe(observation.object, observation.pose.position)
            if base is not None:
                self._apply(
                    [Fact(fluent, (observation.object, base))],
                    [],
                    DeltaCause.PERCEPTION,
                    "perception",
                )

    # -- outputs -------------------------------------------------------------------------
    def _apply(
        self, add: Iterable[Fact], remove: Iterable[Fact], cause: DeltaCause, source: str
    ) -> None:
        try:
            change = self.kb.apply(add, remove)
        except KbError as error:
            log.warning("%s change rejected: %s", cause.value, error)
            return
        if change is not None:
            self._publish(change, cause, source)

    def _publish(self, change: Change, cause: DeltaCause, source: str) -> WorldDelta:
        delta = WorldDelta(
            stamp_ns=self.stamp_ns,
            revision=change.revision,
            added=to_wire(change.added),
            removed=to_wire(change.removed),
            cause=cause,
            expected=change.expected,
            skill_id=change.skill_id,
            source=source,
            run_id=self.run_id,
        )
        state = self.world_state()
        if self.journal is not None:
            self.journal.append(delta)
            self.journal.snapshot(state)
        if self.tracker is not None:
            self._seed_tracker(change.added)
        self.bus.publish(KB_DELTA, delta)
        self.bus.publish(KB_STATE, state)
        return delta

    def _seed_tracker(self, facts: frozenset[Fact] | None = None) -> None:
        """Tell the tracker where the kb now places objects (all, or those in `facts`)."""
        assert self.tracker is not None
        fluent = self.tracker.region_map.fluent
        for fact in self.kb.state.facts_of(fluent) if facts is None else facts:
            if fact.predicate == fluent:
                self.tracker.believe(fact.args[0], fact.args[-1])


def resume(kb: KnowledgeBase, journal: Journal) -> KnowledgeBase:
    """The knowledge base as the journal left it (unchanged if the journal is empty)."""
    snapshot, deltas = journal.load()
    state, revision = kb.state, kb.revision
    if snapshot is not None:
        state, revision = State(from_wire(snapshot.facts)), snapshot.revision
    for delta in deltas:
        if delta.revision != revision + 1:
            raise KbError(
                f"{journal.folder}: journal jumps from revision {revision} to {delta.revision}"
            )
        state = state.apply(from_wire(delta.added), from_wire(delta.removed))
        revision = delta.revision
    return KnowledgeBase(kb.domain, kb.problem, state=state, revision=revision)
