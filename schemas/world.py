"""The knowledge base's world state: facts, revisions, deltas, queries, updates."""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Kind, Message, Topic


class Fact(msgspec.Struct, frozen=True, kw_only=True, order=True):
    """A ground fact. An object fluent's value is its last argument:
    `(= (position cup1) shelf1)` is `Fact(predicate="position", args=["cup1", "shelf1"])`."""

    predicate: str
    args: tuple[str, ...] = ()


class DeltaCause(enum.Enum):
    INITIAL = "initial"  # loaded from the problem file
    PERCEPTION = "perception"  # derived from observations
    SKILL = "skill"  # the outcome of a skill
    UPDATE = "update"  # an explicit kb/update request


class WorldState(Message, frozen=True, kw_only=True):
    """The whole state at `revision` (latched: the latest one is always available)."""

    revision: int
    domain: str
    problem: str
    objects: dict[str, str]  # name -> type
    facts: tuple[Fact, ...]
    run_id: str = ""


class WorldDelta(Message, frozen=True, kw_only=True):
    """What changed from `revision - 1` to `revision`, and why.

    `expected` is true when every change was an effect the running skill (`skill_id`) was
    expected to make: the executor does not treat those as disturbances."""

    revision: int
    added: tuple[Fact, ...] = ()
    removed: tuple[Fact, ...] = ()
    cause: DeltaCause
    expected: bool = False
    skill_id: str = ""
    source: str = ""  # service or client that caused it
    run_id: str = ""


class StateQuery(Message, frozen=True, kw_only=True):
    """Ask for the state; with `predicate`/`args` only the facts matching the pattern
    (an empty string in `args` matches any value)."""

    predicate: str = ""
    args: tuple[str, ...] = ()


class StateUpdate(Message, frozen=True, kw_only=True):
    """A validated update: applied whole or not at all. `base_revision` (if not -1) must be
    the current revision, so concurrent writers cannot overwrite each other unknowingly.
    Adding a fluent's value replaces its old one. Whether the change was expected is the
    kb's judgement (against the running skill's effects), not the writer's."""

    add: tuple[Fact, ...] = ()
    remove: tuple[Fact, ...] = ()
    cause: DeltaCause = DeltaCause.UPDATE
    skill_id: str = ""
    base_revision: int = -1
    source: str = ""


KB_STATE: Topic[WorldState, None] = Topic(
    "kb/state", WorldState, doc="latest world state (latched)"
)
KB_DELTA: Topic[WorldDelta, None] = Topic("kb/delta", WorldDelta, doc="typed delta per revision")
KB_QUERY: Topic[StateQuery, WorldState] = Topic(
    "kb/query",
    StateQuery,
    kind=Kind.QUERYABLE,
    reply=WorldState,
    doc="state or matching facts at the latest revision",
)
KB_UPDATE: Topic[StateUpdate, WorldDelta] = Topic(
    "kb/update",
    StateUpdate,
    kind=Kind.QUERYABLE,
    reply=WorldDelta,
    doc="validated, all-or-nothing update",
)
