"""The goals service's session table: many `GoalMenu` sessions over one moving world.

Rules
    - Session ids are chosen by the client (any non-empty key chunk: no ``/``, ``*``,
      ``$``, ``?``, ``#`` or spaces) or assigned as ``s1``, ``s2``, ... in order of opening,
      skipping ids in use. Opening an id that is already open returns that session as it
      is (a retried open changes nothing). At most ``max_sessions`` are open at a time.
    - Every session works on the table's world: the latest state given to
      :meth:`SessionTable.update`, or the problem's initial state (revision
      :data:`NO_REVISION`) before the first one. A new session opens on it.
    - :meth:`SessionTable.update` with a state of another revision rebases every open
      session (``GoalMenu.rebase``) and returns each one's new view, in order of opening.
      A view after a rebase names in ``dropped`` the choices that became impossible; the
      next choice, back or update replaces it. A new revision with the same facts only
      restamps the views (a rebase would reword the choices for nothing). Updates at the
      current revision change nothing (the latched state is re-sent to new subscribers).
    - Relaxed reachability and the menus' indexes (:class:`IndexCache`) are computed once
      per revision and shared by all sessions.
    - Nothing here reads the clock or depends on set order: the table is a function of
      the calls made on it, in order.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

import msgspec

from schemas.goals import ActionGoal, ArgumentChoice, MenuEntry, MenuView
from services.goals.conditions import reference_condition
from services.goals.errors import ChoiceError, GoalsError
from services.goals.indexes import IndexCache
from services.goals.menu import ActionImpossible, ChoiceImpossible, GoalMenu, RebaseReport
from services.goals.reachability import Reachability, relaxed
from services.goals.references import Reference
from services.goals.vocabulary import Vocabulary
from services.pddl import Domain, Problem, State
from services.pddl.writer import write_condition

NO_REVISION = -1  # the view was built from the problem's initial state, not from the kb
DEFAULT_MAX_SESSIONS = 64
_SESSION_ID = re.compile(r"[^/*$?#\s]+")

ReachabilityFactory = Callable[[Problem, State], Reachability]


class SessionTableError(GoalsError):
    """Root of the session table's errors; the message names the session and the value."""


class UnknownSession(SessionTableError):
    pass


class BadSessionId(SessionTableError):
    pass


class TooManySessions(SessionTableError):
    pass


class BadChoice(SessionTableError):
    """A choice the session's menu does not offer; ``valid`` lists ``index:label``."""

    def __init__(self, session_id: str, error: ChoiceError) -> None:
        super().__init__(f"session {session_id!r}: {error}")
        self.choice = error.choice
        self.valid = error.valid


class SharedReachability:
    """One reachability per state, reused by every session rebased onto that state."""

    def __init__(self, factory: ReachabilityFactory = relaxed) -> None:
        self._factory = factory
        self._state: State | None = None
        self._reach: Reachability | None = None
        self.computed = 0

    def __call__(self, problem: Problem, state: State) -> Reachability:
        if self._reach is None or self._state != state:
            self._reach, self._state = self._factory(problem, state), state
            self.computed += 1
        return self._reach


@dataclass
class Session:
    session_id: str
    menu: GoalMenu
    dropped: tuple[str, ...] = ()


class SessionTable:
    def __init__(
        self,
        problem: Problem,
        vocabulary: Vocabulary | None = None,
        *,
        reachability: ReachabilityFactory = relaxed,
        max_sessions: int = DEFAULT_MAX_SESSIONS,
    ) -> None:
        self.problem = problem
        self.vocabulary = vocabulary
        self.max_sessions = max_sessions
        self.state = problem.init
        self.revision = NO_REVISION
        self.stamp_ns = 0
        self._reach = SharedReachability(reachability)
        self.indexes = IndexCache(problem, vocabulary)
        self._sessions: dict[str, Session] = {}
        self._opened = 0

    # --- the world -----------------------------------------------------------------------

    def update(self, state: State, revision: int, stamp_ns: int = 0) -> list[MenuView]:
        """Move every session onto `state` at `revision`; the views that changed."""
        self.stamp_ns = max(self.stamp_ns, stamp_ns)
        if revision == self.revision:
            return []
        moved = state != self.state
        self.state, self.revision = state, revision
        views = []
        for session in self._sessions.values():
            session.dropped = ()
            if moved:
                chosen = _chosen_words(session.menu)
                session.dropped = _dropped(session.menu.rebase(state), chosen)
            views.append(self.view(session.session_id))
        return views

    # --- sessions ------------------------------------------------------------------------

    @property
    def session_ids(self) -> tuple[str, ...]:
        return tuple(self._sessions)

    def open(self, session_id: str = "") -> MenuView:
        """Open a session (or return the open one of that id) at the action menu."""
        if session_id and not _SESSION_ID.fullmatch(session_id):
            raise BadSessionId(
                f"session id {session_id!r} is not a key chunk "
                "(no '/', '*', '$', '?', '#' or spaces)"
            )
        if session_id in self._sessions:
            return self.view(session_id)
        if len(self._sessions) >= self.max_sessions:
            raise TooManySessions(
                f"{len(self._sessions)} sessions are open, the limit: close one first"
            )
        if not session_id:
            session_id = self._next_id()
        menu = GoalMenu(
            self.problem,
            self.state,
            vocabulary=self.indexes.vocabulary,
            reachability=self._reach,
            indexes=self.indexes,
        )
        self._sessions[session_id] = Session(session_id, menu)
        return self.view(session_id)

    def _next_id(self) -> str:
        while True:
            self._opened += 1
            candidate = f"s{self._opened}"
            if candidate not in self._sessions:
                return candidate

    def choose(self, session_id: str, entry: str) -> MenuView:
        """Take `entry` (an index or a label) of the session's menu."""
        session = self._session(session_id)
        try:
            session.menu.choose(entry)
        except ChoiceError as error:
            raise BadChoice(session_id, error) from None
        session.dropped = ()
        return self.view(session_id)

    def back(self, session_id: str) -> MenuView:
        session = self._session(session_id)
        try:
            session.menu.back()
        except ChoiceError as error:
            raise BadChoice(session_id, error) from None
        session.dropped = ()
        return self.view(session_id)

    def close(self, session_id: str) -> MenuView:
        """Forget the session; its last view is returned, marked closed."""
        view = self.view(session_id)
        del self._sessions[session_id]
        return msgspec.structs.replace(view, closed=True)

    def menu_of(self, session_id: str) -> GoalMenu:
        """The session's menu (to read; changes go through the table)."""
        return self._session(session_id).menu

    def _session(self, session_id: str) -> Session:
        session = self._sessions.get(session_id)
        if session is None:
            shown = ", ".join(self._sessions) or "none"
            raise UnknownSession(f"no open session {session_id!r} (open: {shown})")
        return session

    # --- views ---------------------------------------------------------------------------

    def view(self, session_id: str) -> MenuView:
        """The session's menu as the wire shows it, at the table's revision."""
        session = self._session(session_id)
        return wire_view(
            session.menu,
            session_id=session_id,
            revision=self.revision,
            stamp_ns=self.stamp_ns,
            dropped=session.dropped,
        )


def wire_view(
    menu: GoalMenu,
    *,
    session_id: str = "",
    revision: int = NO_REVISION,
    stamp_ns: int = 0,
    dropped: tuple[str, ...] = (),
) -> MenuView:
    """A session's menu as the wire shows it (offline menus too: no id, no kb revision)."""
    shown = menu.menu
    return MenuView(
        stamp_ns=stamp_ns,
        session_id=session_id,
        revision=revision,
        title=shown.title,
        entries=tuple(
            MenuEntry(label=e.label, formula=e.formula, objects=e.objects, kind=e.kind, key=e.key)
            for e in shown.entries
        ),
        complete=shown.complete,
        goal=wire_goal(menu) if shown.complete else None,
        dropped=dropped,
    )


def _chosen_words(menu: GoalMenu) -> dict[str, str]:
    """How each parameter the user refined reads now, before the world moves on."""
    return {
        a.parameter: menu.describer.reference(a.reference, len(a.candidates), a.candidates.mask)
        for a in menu.arguments
        if a.refined
    }


def _dropped(report: RebaseReport, chosen: dict[str, str]) -> tuple[str, ...]:
    """`action drop` for a lost action; `?t: the red cup [cup1]` for a lost choice."""
    names = []
    for outcome in report.impossible:
        match outcome:
            case ActionImpossible(action):
                names.append(f"action {action}")
            case ChoiceImpossible(parameter, lost):
                words = chosen.get(parameter, "")
                objects = ", ".join(lost)
                names.append(
                    f"{parameter}: {words} [{objects}]" if words else f"{parameter}: {objects}"
                )
    return tuple(names)


def wire_goal(menu: GoalMenu) -> ActionGoal:
    """The complete session's goal: one `ArgumentChoice` per action parameter."""
    goal = menu.goal()
    domain = menu.problem.domain
    return ActionGoal(
        action=goal.action,
        arguments=tuple(
            ArgumentChoice(
                objects=a.objects,
                formula=a.formula,
                words=a.words,
                condition=_description(argument.reference, a.objects, a.open, domain),
            )
            for a, argument in zip(goal.arguments, menu.arguments, strict=True)
        ),
        pddl=goal.pddl,
    )


def _description(
    reference: Reference, objects: tuple[str, ...], open_: bool, domain: Domain
) -> str:
    """The condition of an argument chosen as a set by its description ("" for one
    singled-out object, or a parameter the goal leaves open): re-evaluated on replans."""
    if open_ or len(objects) < 2 or not reference.atoms:
        return ""
    return write_condition(reference_condition(reference, domain))
