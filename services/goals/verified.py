"""Sessions whose complete goals the planner checks before they may be submitted: a
`SessionTable` with `Verifications`.

Rules
    - When a session's goal becomes complete (a choice, a back, a world change), its
      verdict in the current world is looked up; if there is none the goal is asked of
      the planner once (a :class:`Check` the adapter sends), and the view says CHECKING.
      The menu keeps answering meanwhile: the verdict arrives later as an input
      (:meth:`VerifiedSessions.on_verdict`) and the sessions it concerns are pushed again.
    - A goal proved impossible is never shown complete: each session at it goes back one
      step and its view carries the verdict (with the planner's reason); the entry that
      led there is marked impossible on that menu for every session of the world, and
      choosing a marked entry is refused (:class:`ImpossibleChoice`) naming the reason.
    - A submission is refused (:class:`StillChecking`) while the planner checks the goal;
      an UNDECIDED goal may be submitted, its view saying so.
    - A verdict that is stale (the world changed), a second one, or one for a session that
      has moved on meanwhile moves no session; a verdict of this world is still kept (and
      an impossible one marks its entries), whoever asked.
    - Like the table, a function of the calls made on it, in order; no clock.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import msgspec

from schemas.goals import Goal, GoalVerdict, MenuView, VerdictStatus
from schemas.plans import PlanOutcome
from services.goals.choices import resolve
from services.goals.errors import ChoiceError
from services.goals.sessions import SessionTable, SessionTableError
from services.goals.verification import (
    Place,
    Verifications,
    checking,
    goal_key,
    place_of,
    verdict_of,
)
from services.pddl import State


class ImpossibleChoice(SessionTableError):
    """An entry marked impossible: it leads to a goal the planner proved impossible."""


class NotSubmittable(SessionTableError):
    """A session without a complete goal to submit."""


class StillChecking(NotSubmittable):
    """A complete goal the planner has not judged yet."""


@dataclass(frozen=True)
class Check:
    """Ask the planner whether `goal` (`key`; `words`: how it reads) has a plan from the
    world at `revision`."""

    key: str
    goal: Goal
    revision: int
    words: str


@dataclass
class Changes:
    """What a call changed: views to push (in order) and checks to send."""

    views: list[MenuView] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)


@dataclass
class _Tracked:
    led: tuple[Place, str] | None = None  # the menu and entry of the last choice
    goal: str = ""  # the key of the complete goal shown ("" if none)
    stepped_back: GoalVerdict | None = None  # the impossible verdict that sent it back


class VerifiedSessions:
    def __init__(self, table: SessionTable) -> None:
        self.table = table
        self.verifications = Verifications(table.revision)
        self._tracked: dict[str, _Tracked] = {}

    @property
    def revision(self) -> int:
        return self.table.revision

    @property
    def session_ids(self) -> tuple[str, ...]:
        return self.table.session_ids

    # --- the world -----------------------------------------------------------------------

    def update(self, state: State, revision: int, stamp_ns: int = 0) -> Changes:
        moved = state != self.table.state
        same_revision = revision == self.table.revision
        views = self.table.update(state, revision, stamp_ns)
        changes = Changes()
        if same_revision:
            return changes
        self.verifications.move(revision, moved=moved)
        for view in views:
            tracked = self._tracked[view.session_id]
            tracked.stepped_back = None
            if moved:
                tracked.led = None  # rebased: no entry of this world led there
            changes.views.append(self._settle(view.session_id, changes))
        return changes

    # --- sessions ------------------------------------------------------------------------

    def open(self, session_id: str = "") -> Changes:
        view = self.table.open(session_id)
        self._tracked.setdefault(view.session_id, _Tracked())
        return self._one(view.session_id)

    def choose(self, session_id: str, entry: str) -> Changes:
        before = self.table.view(session_id)
        place = place_of(before)
        key = self._key_of(session_id, entry)
        marked = self.verifications.marks(place).get(key) if key else None
        if marked is not None:
            raise ImpossibleChoice(
                f"session {session_id!r}: entry {entry!r} leads to a goal the planner "
                f"proved impossible ({marked.goal}): {marked.reason}"
            )
        self.table.choose(session_id, entry)
        tracked = self._tracked[session_id]
        tracked.led = (place, key) if key else None
        tracked.stepped_back = None
        return self._one(session_id)

    def back(self, session_id: str) -> Changes:
        self.table.back(session_id)
        tracked = self._tracked[session_id]
        tracked.led, tracked.stepped_back = None, None
        return self._one(session_id)

    def close(self, session_id: str) -> MenuView:
        view = self.view(session_id)
        self.table.close(session_id)
        del self._tracked[session_id]
        return msgspec.structs.replace(view, closed=True)

    def submittable(self, session_id: str) -> MenuView:
        """The session's view if its goal may be submitted; else NotSubmittable."""
        view = self.view(session_id)
        if not view.complete or view.goal is None:
            raise NotSubmittable(
                f"session {session_id!r} has no complete goal yet: {view.title}"
                + (f" ({view.verdict.goal} is impossible)" if view.verdict else "")
            )
        if view.verdict is not None and view.verdict.status is VerdictStatus.CHECKING:
            raise StillChecking(
                f"session {session_id!r}: the planner is still checking {view.title}; "
                "its verdict comes on the session's menu"
            )
        return view

    # --- the planner's answers -----------------------------------------------------------

    def on_verdict(
        self, check: Check, outcome: PlanOutcome | None, reason: str, revision: int
    ) -> Changes:
        """The planner's answer to `check` (outcome None: it gave none; `reason` says why)."""
        verdict = verdict_of(outcome, reason, goal=check.words, revision=revision)
        changes = Changes()
        if not self.verifications.decide(check.key, check.revision, verdict):
            return changes
        for session_id, tracked in self._tracked.items():
            if tracked.goal == check.key:
                changes.views.append(self._settle(session_id, changes))
        return changes

    # --- views ---------------------------------------------------------------------------

    def view(self, session_id: str) -> MenuView:
        """The session's view: its verdict and the entries marked impossible."""
        base = self.table.view(session_id)
        tracked = self._tracked[session_id]
        marks = self.verifications.marks(place_of(base))
        entries = base.entries
        if marks:
            entries = tuple(
                msgspec.structs.replace(e, impossible=marks[e.key].reason) if e.key in marks else e
                for e in entries
            )
        verdict = tracked.stepped_back
        if base.complete and base.goal is not None:
            key = goal_key(base.goal)
            verdict = self.verifications.known(key) or checking(base.title, self.revision)
        return msgspec.structs.replace(base, entries=entries, verdict=verdict)

    def _one(self, session_id: str) -> Changes:
        changes = Changes()
        changes.views.append(self._settle(session_id, changes))
        return changes

    def _settle(self, session_id: str, changes: Changes) -> MenuView:
        """The session's view once its complete goal (if any) is known, asked or, proved
        impossible, stepped back from."""
        tracked = self._tracked[session_id]
        base = self.table.view(session_id)
        tracked.goal = ""
        if not base.complete or base.goal is None:
            return self.view(session_id)
        key = goal_key(base.goal)
        if tracked.led is not None:
            self.verifications.led(key, *tracked.led)
        verdict = self.verifications.known(key)
        if verdict is None:
            tracked.goal = key
            if self.verifications.ask(key, self.revision):
                changes.checks.append(Check(key, base.goal, self.revision, base.title))
        elif verdict.status is VerdictStatus.IMPOSSIBLE:
            self.table.back(session_id)
            tracked.led = None
            tracked.stepped_back = verdict
        return self.view(session_id)

    def _key_of(self, session_id: str, entry: str) -> str:
        """The key of the entry `entry` chooses ("" if it chooses none: the table says
        why when it is taken)."""
        try:
            return resolve(self.table.menu_of(session_id).entries, entry).key
        except ChoiceError:
            return ""
