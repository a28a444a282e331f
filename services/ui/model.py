"""What the interfaces show, built only from the bus's messages: the menu of the session,
the goal being carried out with its plans and per-step status, the kb's changes in
words, the latest camera frames and detections, and notices for the user.

Both interfaces (the terminal UI and the web GUI) draw this and nothing else; the bus
adapter (`services.ui.live`) feeds it. It keeps no logic of the system: every field is
a message received, or a message turned into words.

Rules
    - The menu: the reply to this interface's own request always replaces it; a pushed
      view of the same session only when it is newer (a higher kb revision: the world
      changed and the goals service rebased the session), as pushes and replies can
      arrive in either order; and a pushed view carrying the planner's verdict on the goal
      shown while it is being checked (same revision: the verdict came later). `menu_seq`
      counts the menus shown, so a choice made on an older one can be told apart (a double
      click, another browser first). A goal may be submitted once it is complete and no
      longer being checked (`submittable`).
    - The goal: the events of the goal shown update it; the first event of another goal
      shows that one instead (the executor runs one goal at a time). A plan's steps start
      `pending`, become `running`, then `done` or `failed`; a replan marks the plan
      `replaced`, with the reason, and the new plan follows it.
    - Every change calls the listeners with what changed (`menu`, `run`, `changes`,
      `notice`, `camera`), from the thread that brought it; they must not block.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from schemas.camera import CameraInfo, CompressedImage
from schemas.execution import (
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    PlanStarted,
    Replanned,
    StepFailed,
    StepStarted,
    StepSucceeded,
)
from schemas.goals import MenuView, VerdictStatus
from schemas.perception import ObjectObservations
from schemas.world import WorldDelta
from services.cli.render import entry_kind, goal_text, step_number, verdict_text
from services.ui.words import WorldWords

CHANGES_KEPT = 50
NOTICES_KEPT = 5
Listener = Callable[[str], None]


@dataclass
class StepRow:
    number: int  # the goal's step number (counts across replans), 0 until started
    text: str
    status: str = "pending"  # pending | running | done | failed
    detail: str = ""


@dataclass
class PlanRow:
    plan_id: str
    revision: int
    steps: list[StepRow]
    replaced: str = ""  # why a newer plan took over ("" while it is the current plan)


@dataclass
class GoalRun:
    goal_id: str
    sentence: str  # the goal in words, when this interface submitted it
    status: str = "running"  # running | reached | failed | cancelled
    detail: str = ""
    plans: list[PlanRow] = field(default_factory=list)

    @property
    def finished(self) -> bool:
        return self.status != "running"


@dataclass(frozen=True)
class Notice:
    level: str  # info | warning | error
    text: str
    seq: int


@dataclass(frozen=True)
class Frame:
    camera: str
    step: int
    format: str
    data: bytes


class LiveModel:
    """The interfaces' state; thread-safe (bus callbacks and user requests both write)."""

    def __init__(self, words: WorldWords) -> None:
        self.words = words
        self.lock = threading.RLock()
        self.menu: MenuView | None = None
        self.menu_seq = 0
        self.revision = -1  # the latest kb revision seen
        self.run: GoalRun | None = None
        self.changes: deque[str] = deque(maxlen=CHANGES_KEPT)
        self.notices: deque[Notice] = deque(maxlen=NOTICES_KEPT)
        self.frames: dict[str, Frame] = {}
        self.cameras: dict[str, CameraInfo] = {}
        self.detections: dict[str, ObjectObservations] = {}
        self.sentences: dict[str, str] = {}  # goal id -> its words, for goals submitted here
        self.status = "connecting"  # what the interface knows of the system, in words
        self._seq = 0
        self._listeners: list[Listener] = []

    def listen(self, listener: Listener) -> None:
        with self.lock:
            self._listeners.append(listener)

    def _changed(self, what: str) -> None:
        for listener in list(self._listeners):
            listener(what)

    # --- the menu ----------------------------------------------------------------------
    def replied(self, view: MenuView) -> None:
        """The goals service's reply to this interface's request."""
        with self.lock:
            self._show(view)
        self._changed("menu")

    def pushed(self, view: MenuView) -> None:
        """A view the goals service published for the session (see the rules)."""
        with self.lock:
            shown = self.menu
            if shown is None or view.session_id != shown.session_id:
                return
            if view.revision < shown.revision:
                return
            if view.revision == shown.revision and not settles(view, shown):
                return
            self._show(view)
            if view.dropped:
                self._notice("warning", "no longer possible: " + "; ".join(view.dropped))
            if view.verdict is not None and view.verdict.status is VerdictStatus.IMPOSSIBLE:
                self._notice("warning", verdict_text(view.verdict))
        self._changed("menu")

    def _show(self, view: MenuView) -> None:
        self.menu = view
        self.menu_seq += 1

    # --- the kb --------------------------------------------------------------------------
    def delta(self, delta: WorldDelta) -> None:
        with self.lock:
            if delta.revision <= self.revision:
                return  # the same delta again (a latched sample fetched twice)
            self.revision = delta.revision
            self.changes.extend(self.words.delta_lines(delta))
        self._changed("changes")

    # --- the executor --------------------------------------------------------------------
    def event(self, message: ExecutionEvent) -> None:
        with self.lock:
            run = self.run
            if run is None or run.goal_id != message.goal_id:
                if (
                    run is not None
                    and not run.finished
                    and isinstance(message.event, GoalCancelled)
                ):
                    return  # a stale cancel of another goal does not hide the running one
                run = self.run = GoalRun(
                    message.goal_id, self.sentences.get(message.goal_id, message.goal_id)
                )
            self._apply(run, message)
        self._changed("run")

    def _apply(self, run: GoalRun, message: ExecutionEvent) -> None:
        match message.event:
            case PlanStarted(plan_id=plan_id, steps=steps, revision=revision):
                run.plans.append(
                    PlanRow(plan_id, revision, [StepRow(0, self.words.step(s)) for s in steps])
                )
            case StepStarted(plan_id=plan_id, index=index, number=number):
                row = self._step(run, plan_id, index)
                if row is not None:
                    row.status, row.number = "running", step_number(index, number)
            case StepSucceeded(plan_id=plan_id, index=index):
                row = self._step(run, plan_id, index)
                if row is not None:
                    row.status = "done"
            case StepFailed(plan_id=plan_id, index=index, reason=reason):
                row = self._step(run, plan_id, index)
                if row is not None:
                    row.status, row.detail = "failed", reason
            case Replanned(old_plan_id=old, reason=reason, detail=detail):
                for plan in run.plans:
                    if plan.plan_id == old:
                        plan.replaced = f"{reason.value.replace('_', ' ')}: {detail}"
            case GoalReached(by_world=by_world):
                run.status = "reached"
                run.detail = "the world made it true" if by_world else ""
            case GoalFailed(outcome=outcome, reason=reason):
                run.status, run.detail = "failed", f"{outcome.value}: {reason}"
            case GoalCancelled():
                run.status = "cancelled"

    @staticmethod
    def _step(run: GoalRun, plan_id: str, index: int) -> StepRow | None:
        for plan in run.plans:
            if plan.plan_id == plan_id and 0 <= index < len(plan.steps):
                return plan.steps[index]
        return None

    def submitted(self, goal_id: str, sentence: str) -> None:
        """This interface handed the goal `goal_id` to the executor (its words, to show)."""
        with self.lock:
            self.sentences[goal_id] = sentence
            if self.run is None or self.run.goal_id != goal_id:
                self.run = GoalRun(goal_id, sentence)
            else:
                self.run.sentence = sentence
        self._changed("run")

    # --- cameras -------------------------------------------------------------------------
    def frame(self, camera: str, image: CompressedImage) -> None:
        with self.lock:
            self.frames[camera] = Frame(camera, image.step, image.format, image.data)
        self._changed("camera")

    def camera_info(self, camera: str, info: CameraInfo) -> None:
        with self.lock:
            self.cameras[camera] = info

    def observations(self, seen: ObjectObservations) -> None:
        with self.lock:
            self.detections[seen.camera] = seen
        self._changed("camera")

    # --- notices -------------------------------------------------------------------------
    def notice(self, level: str, text: str) -> None:
        with self.lock:
            self._notice(level, text)
        self._changed("notice")

    def _notice(self, level: str, text: str) -> None:
        self._seq += 1
        self.notices.append(Notice(level, text, self._seq))

    def set_status(self, status: str) -> None:
        with self.lock:
            self.status = status
        self._changed("notice")

    # --- for drawing -----------------------------------------------------------------------
    def snapshot(self) -> dict[str, Any]:
        """Everything but the camera images, as JSON-ready data (the web page's state)."""
        with self.lock:
            view = self.menu
            return {
                "status": self.status,
                "revision": self.revision,
                "menu": None if view is None else menu_data(view, self.menu_seq),
                "run": None if self.run is None else run_data(self.run),
                "changes": list(self.changes),
                "notices": [{"level": n.level, "text": n.text, "seq": n.seq} for n in self.notices],
                "cameras": {
                    name: {"step": f.step, "format": f.format} for name, f in self.frames.items()
                },
            }


def checking(view: MenuView) -> bool:
    """Whether the planner is still checking the view's goal."""
    return view.verdict is not None and view.verdict.status is VerdictStatus.CHECKING


def settles(pushed: MenuView, shown: MenuView) -> bool:
    """Whether `pushed` is the planner's verdict on the goal `shown` is being checked."""
    verdict = pushed.verdict
    return (
        checking(shown)
        and verdict is not None
        and verdict.status is not VerdictStatus.CHECKING
        and verdict.goal == shown.title
    )


def submittable(view: MenuView) -> bool:
    return view.complete and view.goal is not None and not checking(view)


def menu_data(view: MenuView, seq: int) -> dict[str, Any]:
    verdict = view.verdict
    return {
        "seq": seq,
        "session": view.session_id,
        "revision": view.revision,
        "title": view.title,
        "complete": view.complete,
        "goal": goal_text(view.goal) if view.goal is not None else "",
        "dropped": list(view.dropped),
        "closed": view.closed,
        "submittable": submittable(view),
        "verdict": None
        if verdict is None
        else {"status": verdict.status.value, "text": verdict_text(verdict)},
        "entries": [
            {
                "key": e.key or e.label,
                "label": e.label,
                "kind": entry_kind(e),
                "count": len(e.objects),
                "impossible": e.impossible,
            }
            for e in view.entries
        ],
    }


def run_data(run: GoalRun) -> dict[str, Any]:
    return {
        "goal_id": run.goal_id,
        "sentence": run.sentence,
        "status": run.status,
        "detail": run.detail,
        "plans": [
            {
                "plan_id": p.plan_id,
                "revision": p.revision,
                "replaced": p.replaced,
                "steps": [
                    {"number": s.number, "text": s.text, "status": s.status, "detail": s.detail}
                    for s in p.steps
                ],
            }
            for p in run.plans
        ],
    }
