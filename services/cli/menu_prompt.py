"""The interactive goal menu, shared by `refplan menu` (menus from PDDL files) and
`refplan session` (menus of the running goals service): show the menu, read a line,
take the choice, until the goal is complete or the user quits.

Rules
    - A line is an entry's number or label (`b` back, `a` any); `q`, `quit` or the end of
      the input quits; an empty line shows the menu again; `?` shows the keys.
    - A number is sent as the label of that line of the menu the user saw (when the label
      is unique there), so a menu that the world changed meanwhile cannot turn "2" into
      another entry: the service refuses a label it no longer offers.
    - A refused choice prints why, with the closest labels, and asks again.
    - A complete goal is returned; with `offer` the user is first asked whether to take it
      (`y` yes, `b` back to change it, `q` quit). With `settle`, a view the goals service
      is still checking with the planner is first replaced by the one with its verdict
      (a goal proved impossible comes back one step, its entry marked).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TextIO

from schemas.goals import CONTROL_KEYS, EntryKind, MenuView, VerdictStatus
from services.cli.names import did_you_mean
from services.cli.render import menu_text

QUIT = frozenset({"q", "quit", "exit"})
BACK = frozenset({"b", "back"})
YES = frozenset({"y", "yes"})
PROMPT = "choose (number or label; b back, a any, q quit, ? help): "
KEYS = (
    "type the number or the label of an entry; 'other' takes the objects no entry named,\n"
    "a (any) accepts every candidate left, b goes back one choice, q quits"
)


class ChoiceRefused(Exception):
    """The menu does not take this choice; the message says why (shown, then asked again)."""


class MenuBackend(Protocol):
    """Where the menu lives: a local session or the goals service."""

    def choose(self, entry: str) -> MenuView: ...

    def back(self) -> MenuView: ...


ReadLine = Callable[[str], str | None]


def line_reader(inp: TextIO, out: TextIO) -> ReadLine:
    """Prompt on `out`, read a line of `inp` and echo it (the input is not a terminal,
    so the transcript shows what was answered); None at the end of the input."""

    def read(prompt: str) -> str | None:
        print(prompt, end="", file=out, flush=True)
        line = inp.readline()
        print(line.rstrip("\n"), file=out, flush=True)
        return line.strip() if line else None

    return read


def terminal_reader() -> ReadLine:
    """`input()` (line editing on a terminal); None at the end of the input (Ctrl-D)."""

    def read(prompt: str) -> str | None:
        try:
            return input(prompt).strip()
        except EOFError:
            print()
            return None

    return read


def checking(view: MenuView) -> bool:
    """Whether the planner is still checking the view's goal."""
    return view.verdict is not None and view.verdict.status is VerdictStatus.CHECKING


def sent_entry(view: MenuView, text: str) -> str:
    """What to send for `text` typed at `view`: for a numbered line, the control's reserved
    key (`:other`) or the label if it is unique on the menu; else `text` as typed."""
    if not text.isdigit():
        return text
    index = int(text)
    if not 0 <= index < len(view.entries):
        return text
    entry = view.entries[index]
    if entry.kind in CONTROL_KEYS:
        return CONTROL_KEYS[entry.kind]
    labels = [e.label for e in view.entries]
    return entry.label if labels.count(entry.label) == 1 else text


def means_back(view: MenuView, text: str) -> bool:
    """`b`/`back` go back, unless an entry of this menu is labelled so (then they choose it;
    `:back` always goes back)."""
    lowered = text.lower()
    if lowered == CONTROL_KEYS[EntryKind.BACK]:
        return True
    return lowered in BACK and all(
        e.label.lower() != lowered for e in view.entries if e.kind not in CONTROL_KEYS
    )


def refusal_text(error: ChoiceRefused, view: MenuView, text: str) -> str:
    hint = "" if text.isdigit() else did_you_mean(text, [e.label for e in view.entries])
    return f"  {error}" + (f"\n  {hint}" if hint else "")


def dialogue(
    view: MenuView,
    backend: MenuBackend,
    read: ReadLine,
    out: TextIO,
    *,
    offer: str = "",
    latest: Callable[[MenuView], MenuView] | None = None,
    settle: Callable[[MenuView], MenuView] | None = None,
) -> MenuView | None:
    """Run the menu until its goal is complete (returned) or the user quits (None).
    `offer` is the question asked of a complete goal ("" returns it at once); `latest`
    maps the shown view to a newer one pushed meanwhile (a world change); `settle` a view
    being checked to the one with the planner's verdict."""
    show = True
    while True:
        if latest is not None:
            newer = latest(view)
            show = show or newer is not view
            view = newer
        if settle is not None and checking(view):
            if show:
                print(menu_text(view), file=out, flush=True)
            view, show = settle(view), True
        if show:
            print(menu_text(view), file=out, flush=True)
        show = True
        if view.complete:
            if not offer:
                return view
            answer = read(f"{offer} [y]es, [b]ack, [q]uit: ")
            if answer is None or answer.lower() in QUIT:
                return None
            if answer.lower() in YES:
                return view
            if answer.lower() not in BACK:
                show = False
                continue
            view = backend.back()
            continue
        line = read(PROMPT)
        if line is None or line.lower() in QUIT:
            return None
        if line in ("", "?", "h", "help"):
            if line:
                print(KEYS, file=out)
                show = False
            continue
        try:
            view = (
                backend.back() if means_back(view, line) else backend.choose(sent_entry(view, line))
            )
        except ChoiceRefused as error:
            print(refusal_text(error, view, line), file=out)
            show = False
