"""The interfaces' link to a running stack: bus subscriptions that feed a `LiveModel`, and
the user's requests (choose, back, submit, cancel) sent to the goals service and the
executor, every refusal turned into a notice that says what happened.

Rules
    - One goals session per interface process, owned by it (its owner token): every
      terminal or browser tab of that process shows and drives the same session.
    - A request names the menu it was made on (`seen`, the model's `menu_seq`); when the
      menu shown is another by the time it is handled (a double click, another browser,
      a world change) nothing is sent and the notice says so. Requests are handled one
      at a time.
    - A goal is submitted once: the session's menu after a submission is a new session's
      root menu, and a second submit of the same menu is refused naming the goal it
      became.
    - The goals service losing the session (it restarted) opens a new one, saying so; a
      service whose liveliness token goes away is reported (the executor while running a
      goal: the goal goes on when it restarts), and again when it comes back.
    - Bus callbacks only update the model; requests are never sent from them.
"""

from __future__ import annotations

import contextlib
import threading
import uuid
from collections.abc import Callable
from pathlib import Path

from schemas.camera import CAMERA_IMAGE, CAMERA_INFO, CameraInfo, CompressedImage
from schemas.errors import ErrorCode
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL, CancelGoal, ExecutionEvent
from schemas.goals import (
    GOALS_MENU,
    GOALS_SESSION_OWNER,
    MenuBack,
    MenuOpen,
    MenuSubmit,
    MenuView,
)
from schemas.health import HEALTH
from schemas.perception import PERCEPTION_OBJECTS, ObjectObservations
from schemas.world import KB_DELTA, KB_QUERY, StateQuery, WorldDelta, WorldState
from services.cli.client import DOMAINS, CommandError, load_world_domain, request
from services.cli.exits import EXIT_USAGE
from services.cli.menu_prompt import ChoiceRefused
from services.cli.session import RemoteSession
from services.goals.errors import VocabularyError
from services.goals.vocabulary import Vocabulary
from services.runtime.bus import Bus, Declaration, RequestError
from services.ui.model import LiveModel, submittable
from services.ui.words import WorldWords

WATCHED = ("goals", "executor")


def world_words(
    bus: Bus, timeout_s: float, domain: Path | None = None, vocabulary: Path | None = None
) -> tuple[WorldWords, WorldState]:
    """The words of the kb's world: its objects from `kb/query`, the function names of
    its domain, and the domain's vocabulary (`domains/<domain>/vocabulary.toml` unless
    given; the default words if there is none)."""
    world: WorldState = request(bus, KB_QUERY, StateQuery(), "kb", timeout_s)
    pddl = load_world_domain(world.domain, domain)
    path = vocabulary or DOMAINS / world.domain / "vocabulary.toml"
    try:
        words = Vocabulary.load(path, pddl) if vocabulary or path.exists() else Vocabulary.default()
    except VocabularyError as error:
        raise CommandError(str(error), EXIT_USAGE) from None
    return WorldWords(words, set(pddl.functions), world.objects, pddl), world


class SessionGone(CommandError):
    """The goals service no longer knows the session (it restarted, or closed it)."""


class _Session(RemoteSession):
    def _failure(self, error: RequestError) -> Exception:
        if error.reply.service and error.code is ErrorCode.NOT_FOUND:
            return SessionGone(f"the goals service lost session {self.session_id}")
        return super()._failure(error)


class LiveSession:
    """See the module's rules. `prefix` starts the ids of sessions and goals made here."""

    def __init__(self, bus: Bus, model: LiveModel, timeout_s: float, prefix: str = "ui") -> None:
        self.bus = bus
        self.model = model
        self.timeout_s = timeout_s
        self.prefix = prefix
        self._requests = threading.Lock()
        self._session: RemoteSession | None = None
        self._owner: Declaration | None = None
        self._submitted: dict[int, str] = {}  # menu seq -> the goal id it was submitted as
        self._submitted_from: dict[str, str] = {}  # ended session -> the goal it submitted
        self._alive: dict[str, bool] = {}
        self._closed = False
        self._started = False  # start() tried to open the session

    # --- wiring --------------------------------------------------------------------------
    def start(self, revision: int = -1) -> None:
        """Subscribe, then open the session (its root menu is in the model on return)."""
        model = self.model
        with model.lock:
            model.revision = max(model.revision, revision)
        self.bus.subscribe(GOALS_MENU, lambda view, _key: model.pushed(view))
        self.bus.subscribe(EXECUTOR_EVENTS, self._on_event)
        self.bus.subscribe(KB_DELTA, self._on_delta)
        self.bus.subscribe(CAMERA_IMAGE, self._on_image)
        self.bus.subscribe(CAMERA_INFO, self._on_camera_info)
        self.bus.subscribe(PERCEPTION_OBJECTS, self._on_objects)
        for service in WATCHED:
            self.bus.watch_tokens(self.bus.key(HEALTH, service), self._on_token)
        with self._requests:
            try:
                self._open("")
            except CommandError as error:  # shown; the menu opens once goals is up
                self.model.notice("error", f"{error}: the menu opens when it is up")
            self._started = True
        router = getattr(self.bus, "router", "")
        model.set_status(f"connected to {router}" if router else "connected")

    def _on_event(self, message: ExecutionEvent, _key: str) -> None:
        self.model.event(message)

    def _on_delta(self, delta: WorldDelta, _key: str) -> None:
        self.model.delta(delta)

    def _on_image(self, image: CompressedImage, key: str) -> None:
        self.model.frame(key.split("/")[-2], image)

    def _on_camera_info(self, info: CameraInfo, key: str) -> None:
        self.model.camera_info(key.split("/")[-2], info)

    def _on_objects(self, seen: ObjectObservations, _key: str) -> None:
        self.model.observations(seen)

    def _on_token(self, key: str, alive: bool) -> None:
        service = key.rsplit("/", 1)[-1]
        was = self._alive.get(service)
        self._alive[service] = alive
        if self._closed:
            return
        if service == "goals" and alive and self._session is None and self._started:
            self._reopen_soon("the goals service is up: the menu was opened", only_if_none=True)
        if was is None or was == alive:
            return  # the first report of a token says what was already there
        gone = sorted(name for name, up in self._alive.items() if not up)
        router = getattr(self.bus, "router", "")
        where = f"connected to {router}" if router else "connected"
        self.model.set_status(where + (f"; not answering: {', '.join(gone)}" if gone else ""))
        if not alive:
            run = self.model.run
            if service == "executor" and run is not None and not run.finished:
                self.model.notice(
                    "error",
                    f"the executor went away while running {run.goal_id}; "
                    "it takes the goal up again when it restarts",
                )
            else:
                self.model.notice("error", f"the {service} service went away")
            return
        self.model.notice("info", f"the {service} service is back")
        if service == "goals" and self._session is not None:  # its sessions died with it
            self._reopen_soon("the goals service restarted: a new menu was opened")

    def _reopen_soon(self, why: str, only_if_none: bool = False) -> None:
        """A new session, off the bus's thread (a request waits for its reply); with
        `only_if_none`, unless one was opened meanwhile."""
        threading.Thread(target=self._reopen, args=(why, only_if_none), daemon=True).start()

    def _reopen(self, why: str, only_if_none: bool) -> None:
        with self._requests:
            if self._closed or (only_if_none and self._session is not None):
                return
            try:
                self._open(why)
            except CommandError as error:
                self.model.notice("error", str(error))

    # --- the session ---------------------------------------------------------------------
    def _open(self, why: str) -> None:
        """A new session, owned by this process (callers hold the request lock)."""
        old, self._session = self._session, None
        if old is not None:
            old.close()
        if self._owner is not None:
            with contextlib.suppress(Exception):
                self._owner.undeclare()
        session = _Session(self.bus, self.timeout_s)
        session.session_id = f"{self.prefix}-{uuid.uuid4().hex[:8]}"
        self._owner = self.bus.declare_token(self.bus.key(GOALS_SESSION_OWNER, session.session_id))
        self.model.replied(session.ask(MenuOpen(session_id=session.session_id)))
        self._session = session
        if why:
            self.model.notice("info", why)

    def choose(self, key: str, seen: int | None = None) -> bool:
        """Take the entry with `key` (a `MenuEntry.key`) of the menu `seen`."""
        return self._act(seen, lambda s: s.choose(key), f"choose {key!r}")

    def back(self, seen: int | None = None) -> bool:
        return self._act(seen, lambda s: s.ask(MenuBack(session_id=s.session_id)), "go back")

    def submit(self, seen: int | None = None) -> str:
        """Hand the complete goal to the executor; its goal id ("" if refused)."""
        goal_id = f"{self.prefix}-{uuid.uuid4().hex[:8]}"
        with self._requests:
            session, view = self._ready(seen, "submit")
            if session is None or view is None:
                return ""
            if not view.complete:
                self.model.notice("warning", f"the goal is not complete yet: {view.title}")
                return ""
            if not submittable(view):
                self.model.notice("warning", f"the planner is still checking: {view.title}")
                return ""
            self.model.submitted(goal_id, view.title)
            try:
                session.ask(MenuSubmit(session_id=session.session_id, goal_id=goal_id))
            except (ChoiceRefused, CommandError) as error:
                self.model.notice("error", f"the goal was not submitted: {error}")
                return ""
            self._submitted[self.model.menu_seq] = goal_id
            self._submitted_from[session.session_id] = goal_id
            self.model.notice("info", f"{goal_id} submitted: {view.title}")
            try:
                self._open("")  # the next goal starts from a fresh menu
            except CommandError as error:
                self.model.notice("error", str(error))
            return goal_id

    def submitted_from(self, session_id: str) -> str:
        """The goal a session ended by submitting ("" if it did not)."""
        return self._submitted_from.get(session_id, "")

    def _ready(self, seen: int | None, what: str) -> tuple[RemoteSession | None, MenuView | None]:
        """The session and the menu to act on, or (None, None) with a notice saying why
        not (callers hold the request lock)."""
        if self._session is None or self.model.menu is None:
            self.model.notice("error", "no menu session is open (is the goals service up?)")
            return None, None
        if seen is not None and seen != self.model.menu_seq:
            if submitted := self._submitted.get(seen):
                text = f"that goal was already submitted as {submitted}: not submitted again"
            else:
                text = (
                    f"the menu changed before your {what} arrived (menu {seen}, now "
                    f"{self.model.menu_seq}): nothing was done; the current menu is shown"
                )
            self.model.notice("warning", text)
            return None, None
        return self._session, self.model.menu

    def _act(self, seen: int | None, call: Callable[[RemoteSession], MenuView], what: str) -> bool:
        with self._requests:
            session, _view = self._ready(seen, what)
            if session is None:
                return False
            try:
                view = call(session)
            except ChoiceRefused as error:
                self.model.notice("warning", f"cannot {what}: {error}")
                return False
            except SessionGone as error:
                self._recover(str(error))
                return False
            except CommandError as error:
                self.model.notice("error", str(error))
                return False
            self.model.replied(view)
            return True

    def _recover(self, error: str) -> None:
        try:
            self._open(f"{error}: a new menu was opened")
        except CommandError as again:
            self.model.notice("error", f"{error}; and a new session failed: {again}")

    def cancel(self) -> bool:
        """Cancel the goal shown, if it is running."""
        run = self.model.run
        if run is None or run.finished:
            self.model.notice("warning", "no goal is running: nothing to cancel")
            return False
        try:
            request(
                self.bus, EXECUTOR_GOAL, CancelGoal(goal_id=run.goal_id), "executor", self.timeout_s
            )
        except CommandError as error:
            self.model.notice("error", f"cannot cancel {run.goal_id}: {error}")
            return False
        self.model.notice("info", f"cancel of {run.goal_id} accepted")
        return True

    def close(self) -> None:
        with self._requests:
            self._closed = True
            if self._session is not None:
                self._session.close()
                self._session = None
