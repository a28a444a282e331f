"""The terminal UI (`refplan tui`): the goal menu as a selectable list, the goal so far on
top, the plan with per-step status and the kb's changes beside it, notices below. It
draws a `LiveModel` and sends the user's keys through a `LiveSession`; nothing else.

Keys
    - Up/Down move in the menu, Enter takes the highlighted entry; a number highlights
      that entry (two digits for entries past 9) and takes it at once when no longer
      number starts with it.
    - `b` back, `o` other, `a` any (when the menu has them), `s` submits a complete goal
      (Enter on a complete goal does too), `c` cancels the running goal, `q` quits.
    - The planner's verdict on a complete goal reads beside it: while it checks, the
      submit line is disabled; an entry leading to a goal it proved impossible is marked
      and disabled.
Fits an 80x24 terminal: the menu takes the left half, plan and changes the right.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import ClassVar

from rich.console import Group
from rich.text import Text
from textual import events
from textual.app import App, ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.widgets import Footer, OptionList, Static
from textual.widgets.option_list import Option

from schemas.goals import CONTROL_KEYS, EntryKind, MenuView, VerdictStatus
from services.cli.render import entry_kind, verdict_text
from services.ui.live import LiveSession
from services.ui.model import GoalRun, LiveModel, submittable

SUBMIT = ":submit"  # the list's own line for a complete goal (not a menu entry)
STATUS_MARK = {"pending": " ", "running": ">", "done": "+", "failed": "x"}
STATUS_STYLE = {"pending": "dim", "running": "bold yellow", "done": "green", "failed": "bold red"}
NOTICE_STYLE = {"info": "cyan", "warning": "yellow", "error": "bold red"}
CHANGES_SHOWN = 4
_COUNTED = frozenset({"refine", "other", "any"})


def entry_line(index: int, label: str, kind: str, count: int) -> Text:
    shown = f"{label} ({count})" if kind in _COUNTED else label
    key = {"back": "b", "any": "a", "other": "o"}.get(kind, str(index))
    return Text.assemble((f"{key:>2} ", "dim"), shown)


def plan_text(run: GoalRun | None) -> Group:
    """The goal being carried out: its words, its status, why the previous plan was
    replaced, then the current plan's steps, one line each."""
    if run is None:
        return Group(Text("no goal yet", style="dim"))
    style = {"reached": "bold green", "failed": "bold red", "cancelled": "yellow"}.get(
        run.status, "bold"
    )
    head = Text.assemble((f"{run.goal_id} {run.status}", style), f": {run.sentence}")
    if run.detail:
        head.append(f"\n{run.detail}", style=style)
    parts: list[Text] = [head]
    if len(run.plans) > 1:
        parts.append(Text(f"replanned: {run.plans[-2].replaced}", style="yellow"))
    if run.plans:
        steps = Text(no_wrap=True, overflow="ellipsis")
        for step in run.plans[-1].steps:
            number = f"{step.number}." if step.number else ""
            steps.append(
                f"{STATUS_MARK[step.status]} {number:>3} {step.text}\n",
                style=STATUS_STYLE[step.status],
            )
        steps.rstrip()
        parts.append(steps)
    return Group(*parts)


def one_line_each(lines: list[str]) -> Text:
    """Lines cut to the panel's width (with an ellipsis) rather than wrapped."""
    return Text("\n".join(lines), no_wrap=True, overflow="ellipsis")


class GoalApp(App[None]):
    """See the module's docstring."""

    TITLE = "refplan"
    CSS = """
    #goal { height: auto; max-height: 3; padding: 0 1; background: $boost; text-style: bold; }
    #notices { height: auto; max-height: 3; padding: 0 1; }
    #body { height: 1fr; }
    #menu { width: 30; height: 1fr; }
    #side { width: 1fr; height: 1fr; }
    #plan { height: 1fr; padding: 0 1; }
    #changes {
        height: auto; max-height: 5; padding: 0 1; color: $text-muted;
        text-wrap: nowrap; text-overflow: ellipsis;
    }
    """
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("b", "go_back", "back"),
        Binding("o", "control('other')", "other"),
        Binding("a", "control('any')", "any"),
        Binding("s", "submit", "submit"),
        Binding("c", "cancel", "cancel goal"),
        Binding("q", "quit", "quit"),
    ]

    def __init__(self, model: LiveModel, live: LiveSession) -> None:
        super().__init__()
        self.model = model
        self.live = live
        self._digits = ""
        self._loop: asyncio.AbstractEventLoop | None = None
        self._shown_seq = -1
        self._refresh_due = False

    def compose(self) -> ComposeResult:
        yield Static(id="goal")
        yield Static(id="notices")
        with Horizontal(id="body"):
            yield OptionList(id="menu")
            with Vertical(id="side"):
                yield Static(id="plan")
                yield Static(id="changes")
        yield Footer()

    def on_mount(self) -> None:
        self._loop = asyncio.get_running_loop()
        self.model.listen(self._on_model)
        self.redraw()
        self.query_one("#menu", OptionList).focus()

    # --- drawing -------------------------------------------------------------------------
    def _on_model(self, _what: str) -> None:
        """From any thread: one redraw soon, however many changes came meanwhile."""
        loop = self._loop
        if loop is None or self._refresh_due or loop.is_closed():
            return
        self._refresh_due = True
        loop.call_soon_threadsafe(self.redraw)

    def redraw(self) -> None:
        self._refresh_due = False
        with self.model.lock:
            view, seq = self.model.menu, self.model.menu_seq
            run = self.model.run
            notices = list(self.model.notices)[-2:]
            changes = list(self.model.changes)[-CHANGES_SHOWN:]
            status = self.model.status
        self.query_one("#goal", Static).update(self._goal_line(view))
        lines = Text(status, style="dim")
        for notice in notices:
            lines.append(f"\n{notice.text}", style=NOTICE_STYLE.get(notice.level, ""))
        self.query_one("#notices", Static).update(lines)
        self.query_one("#plan", Static).update(plan_text(run))
        self.query_one("#changes", Static).update(
            one_line_each(changes) if changes else Text("no kb changes yet", style="dim")
        )
        if seq != self._shown_seq:
            self._shown_seq = seq
            self._fill_menu(view)

    @staticmethod
    def _goal_line(view: MenuView | None) -> Text:
        if view is None:
            return Text("no menu (is the goals service running?)")
        verdict = view.verdict
        if verdict is not None and not submittable(view):
            style = "yellow" if verdict.status is VerdictStatus.CHECKING else "red"
            return Text.assemble(view.title, (f" - {verdict_text(verdict)}", style))
        if view.complete:
            said = f" ({verdict_text(verdict)})" if verdict is not None else ""
            style = "yellow" if verdict and verdict.status is VerdictStatus.UNDECIDED else "green"
            return Text.assemble(view.title, (f" - complete{said}: Enter or s submits", style))
        return Text(view.title)

    def _fill_menu(self, view: MenuView | None) -> None:
        menu = self.query_one("#menu", OptionList)
        menu.clear_options()
        if view is None:
            return
        options = []
        if view.complete:
            options.append(
                Option(
                    Text("submit this goal to the robot", "bold green"),
                    SUBMIT,
                    disabled=not submittable(view),
                )
            )
        for index, entry in enumerate(view.entries):
            line = entry_line(index, entry.label, entry_kind(entry), len(entry.objects))
            if entry.impossible:
                line = Text.assemble(line, ("  impossible", "red"))
            options.append(Option(line, entry.key or entry.label, disabled=bool(entry.impossible)))
        menu.add_options(options)
        menu.highlighted = 0 if options else None

    # --- input ---------------------------------------------------------------------------
    def on_option_list_option_selected(self, selected: OptionList.OptionSelected) -> None:
        key = selected.option.id
        if key == SUBMIT:
            self.action_submit()
        elif key is not None:
            self._send(self.live.choose, key)

    def on_key(self, event: events.Key) -> None:
        if event.character is None or not event.character.isdigit():
            self._digits = ""
            return
        view = self.model.menu
        if view is None:
            return
        event.stop()
        offset = 1 if view.complete else 0  # the submit line comes first
        typed = self._digits + event.character
        if int(typed) >= len(view.entries):
            typed = event.character
        index = int(typed)
        if index >= len(view.entries):
            self._digits = ""
            self.model.notice("warning", f"no entry {index} on this menu")
            return
        menu = self.query_one("#menu", OptionList)
        menu.highlighted = index + offset
        if index == 0 or index * 10 >= len(view.entries):  # no longer number starts so
            self._digits = ""
            key = view.entries[index].key or view.entries[index].label
            self._send(self.live.choose, key)
        else:
            self._digits = typed

    def action_go_back(self) -> None:
        self._send_plain(self.live.back)

    def action_control(self, kind: str) -> None:
        view = self.model.menu
        control = CONTROL_KEYS[EntryKind(kind)]
        if view is None or all(e.key != control and entry_kind(e) != kind for e in view.entries):
            self.model.notice("warning", f"this menu has no '{kind}'")
            return
        self._send(self.live.choose, control)

    def action_submit(self) -> None:
        self._send_plain(self.live.submit)

    def action_cancel(self) -> None:
        self.run_worker(self.live.cancel, thread=True, group="requests")

    def _send(self, call: Callable[[str, int], object], key: str) -> None:
        """`call(key, menu seq)` off the event loop (a request waits for its reply)."""
        seq = self.model.menu_seq
        self.run_worker(lambda: call(key, seq), thread=True, group="requests")

    def _send_plain(self, call: Callable[[int], object]) -> None:
        seq = self.model.menu_seq
        self.run_worker(lambda: call(seq), thread=True, group="requests")
