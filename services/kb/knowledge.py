"""The knowledge base: the world state, its revisions, and what each change meant.

Rules:
- Every update is checked against the domain before anything changes: an unknown
  predicate or function, a wrong arity, an unknown object or an argument (or a fluent's
  value) of the wrong type rejects the whole update (`InvalidFact`) and leaves the state as
  it was.
- The domain's meaning bounds the state (`ForbiddenChange`): a static predicate or
  function (one no action's effect mentions, such as `connected`) never changes after the
  problem's initial state; a fluent never loses its value without getting a new one.
- Object fluents stay functional: adding `(position cup1 shelf2)` removes the value
  `cup1` had; two values for one fluent in one update are an error.
- A change that alters nothing makes no revision. Each effective change makes exactly one.
- `propose` computes a change without making it; `commit` makes it. The service journals
  the change in between (write-ahead), so a change is in memory only once it is on disk.
- A change is *expected* when every fact it adds or removes is among the effects of the
  skill running at that moment (`skill_started` .. `skill_ended`), as the domain's action
  model predicts them from the state the skill started in.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from services.kb.errors import ForbiddenChange, InvalidFact, InvalidSkill, KbError, StaleUpdate
from services.pddl import Domain, Fact, PddlError, Problem, State
from services.pddl.model import Add, Assign, Delete, Effect, ForallEffect, When
from services.pddl.semantics import effects

__all__ = ["Change", "KbError", "KnowledgeBase", "Proposal", "RunningSkill", "changeable"]


@dataclass(frozen=True)
class Change:
    """One effective change of the state: revision `revision - 1` -> `revision`."""

    revision: int
    added: frozenset[Fact]
    removed: frozenset[Fact]
    expected: bool
    skill_id: str


@dataclass(frozen=True)
class Proposal:
    """A change checked against the domain and not yet made, and the state it leads to."""

    change: Change
    state: State


@dataclass(frozen=True)
class RunningSkill:
    skill_id: str
    adds: frozenset[Fact]
    deletes: frozenset[Fact]

    def explains(self, added: Iterable[Fact], removed: Iterable[Fact]) -> bool:
        return self.adds.issuperset(added) and self.deletes.issuperset(removed)


class KnowledgeBase:
    def __init__(
        self, domain: Domain, problem: Problem, *, state: State | None = None, revision: int = 0
    ) -> None:
        self.domain = domain
        self.problem = problem
        self.state = problem.init if state is None else state
        self.revision = revision
        self.running: RunningSkill | None = None
        self._objects = problem.all_objects()
        self._changeable = changeable(domain)

    # -- validation ---------------------------------------------------------------------
    def check_fact(self, fact: Fact) -> None:
        """Raise KbError unless `fact` is well-formed for the domain and problem."""
        if fact.predicate in self.domain.predicates:
            params = self.domain.predicates[fact.predicate].params
            types = [p.type for p in params]
        elif fact.predicate in self.domain.functions:
            function = self.domain.functions[fact.predicate]
            types = [p.type for p in function.params] + [function.value_type]
        else:
            known = sorted([*self.domain.predicates, *self.domain.functions])
            raise InvalidFact(
                f"unknown predicate or function {fact.predicate!r} in {fact} "
                f"(known: {', '.join(known)})"
            )
        if len(fact.args) != len(types):
            raise InvalidFact(
                f"{fact}: {fact.predicate!r} takes {len(types)} arguments, got {len(fact.args)}"
            )
        for position, (arg, wanted) in enumerate(zip(fact.args, types, strict=True), start=1):
            actual = self._objects.get(arg)
            if actual is None:
                raise InvalidFact(f"{fact}: unknown object {arg!r} (argument {position})")
            if not self.domain.is_subtype(actual, wanted):
                raise InvalidFact(
                    f"{fact}: argument {position} {arg!r} is a {actual}, not a {wanted}"
                )

    def _normalise(
        self, add: Iterable[Fact], remove: Iterable[Fact]
    ) -> tuple[set[Fact], set[Fact]]:
        add, remove = set(add), set(remove)
        for fact in (*add, *remove):
            self.check_fact(fact)
        assigned: dict[tuple[str, tuple[str, ...]], Fact] = {}
        for fact in sorted(add):
            if not self.domain.is_function(fact.predicate):
                continue
            fluent = (fact.predicate, fact.args[:-1])
            if fluent in assigned:
                raise InvalidFact(
                    f"two values for one fluent in one update: {assigned[fluent]} and {fact}"
                )
            assigned[fluent] = fact
            old = self.state.value(fact.predicate, fact.args[:-1])
            if old is not None and old != fact.args[-1]:
                remove.add(Fact(fact.predicate, (*fact.args[:-1], old)))
        for fact in sorted(remove - add):
            fluent = (fact.predicate, fact.args[:-1])
            defined = self.domain.is_function(fact.predicate) and fact in self.state
            if defined and fluent not in assigned:
                raise ForbiddenChange(
                    f"removing {fact} leaves ({fact.predicate} {' '.join(fact.args[:-1])}) "
                    "without a value: a fluent gets a new value, it is never undefined"
                )
        return add, remove

    def _check_changeable(self, added: frozenset[Fact], removed: frozenset[Fact]) -> None:
        for fact in sorted(added | removed):
            if fact.predicate not in self._changeable:
                verb = "adding" if fact in added else "removing"
                raise ForbiddenChange(
                    f"{verb} {fact}: {fact.predicate!r} is static (no action of domain "
                    f"{self.domain.name!r} changes it), so it keeps its initial value"
                )

    # -- changes -------------------------------------------------------------------------
    def propose(
        self, add: Iterable[Fact] = (), remove: Iterable[Fact] = (), *, base_revision: int = -1
    ) -> Proposal | None:
        """Check an update and compute its change, changing nothing; None if it would change
        nothing. Raises a KbError kind."""
        if base_revision not in (-1, self.revision):
            raise StaleUpdate(
                f"stale update: based on revision {base_revision}, "
                f"the state is at revision {self.revision}"
            )
        add, remove = self._normalise(add, remove)
        removed = frozenset(f for f in remove - add if f in self.state)
        added = frozenset(f for f in add if f not in self.state)
        if not added and not removed:
            return None
        self._check_changeable(added, removed)
        running = self.running
        change = Change(
            revision=self.revision + 1,
            added=added,
            removed=removed,
            expected=running is not None and running.explains(added, removed),
            skill_id=running.skill_id if running else "",
        )
        return Proposal(change=change, state=self.state.apply(added, removed))

    def commit(self, proposal: Proposal) -> Change:
        """Make a proposed change; it must follow the current revision."""
        if proposal.change.revision != self.revision + 1:
            raise StaleUpdate(
                f"stale proposal: revision {proposal.change.revision} does not follow "
                f"revision {self.revision}"
            )
        self.state, self.revision = proposal.state, proposal.change.revision
        return proposal.change

    def apply(
        self, add: Iterable[Fact] = (), remove: Iterable[Fact] = (), *, base_revision: int = -1
    ) -> Change | None:
        """Propose and commit at once (nothing to journal in between)."""
        proposal = self.propose(add, remove, base_revision=base_revision)
        return None if proposal is None else self.commit(proposal)

    def skill_started(self, skill_id: str, action: str, args: tuple[str, ...]) -> None:
        """Remember what the skill will change, as predicted from the current state."""
        schema = self.domain.actions.get(action)
        if schema is None:
            raise InvalidSkill(f"skill {skill_id!r}: unknown action {action!r}")
        try:
            adds, deletes = effects(schema, args, self.state, self.problem)
        except PddlError as error:
            raise InvalidSkill(f"skill {skill_id!r}: {error}") from None
        self.running = RunningSkill(skill_id=skill_id, adds=adds, deletes=deletes)

    def skill_ended(self, skill_id: str) -> None:
        if self.running is not None and self.running.skill_id == skill_id:
            self.running = None

    def matching(self, predicate: str, args: tuple[str, ...]) -> list[Fact]:
        """Facts of `predicate` whose arguments match `args` ('' matches anything), sorted."""
        if predicate not in self.domain.predicates and predicate not in self.domain.functions:
            raise InvalidFact(f"unknown predicate or function {predicate!r}")
        return sorted(
            f
            for f in self.state.facts_of(predicate)
            if len(args) <= len(f.args)
            and all(a in ("", v) for a, v in zip(args, f.args, strict=False))
        )


def changeable(domain: Domain) -> frozenset[str]:
    """The predicates and functions some action's effect mentions; all others are static."""
    found: set[str] = set()

    def collect(effect: Effect) -> None:
        match effect:
            case Add(atom) | Delete(atom):
                found.add(atom.predicate)
            case Assign(fluent, _):
                found.add(fluent.function)
            case When(_, inner) | ForallEffect(_, inner):
                for nested in inner:
                    collect(nested)

    for action in domain.actions.values():
        for effect in action.effects:
            collect(effect)
    return frozenset(found)
