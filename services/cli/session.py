"""`refplan session`: formulate a goal on the running system's goals service, and hand it
to the executor.

Unlike `refplan menu` (which reads PDDL files), the session lives in the goals service and
follows the kb: its menu is built from the world as it is now, and rebased when it changes
(the new menu is shown, with what the change made impossible). Both commands show menus
the same way (services.cli.render, services.cli.menu_prompt).

    refplan session                                  # interactive: type a number or label
    refplan session --choose drop --choose 2 --json  # scripted, one menu per JSON line
    refplan session --choose drop --choose 2 --submit --id g1   # ... then execute it

Interactive, a complete goal is offered for submission (y/b/q) once the planner has
checked it (the goals service asks it): a goal proved impossible is shown so, one step
back, and one the planner could not decide within its search budget is offered saying
that. Once submitted, its execution is followed to the end as `refplan goal` does. The session is closed when the
command ends, and also if it dies: the command holds the session's owner token, and the
goals service closes the session when the token disappears.

Exit status: 0 done (or quit without a goal), 1 the goal failed or no system, 2 a choice
not on the menu, or a goal that is not complete (or proved impossible) for --submit.
"""

from __future__ import annotations

import argparse
import contextlib
import queue
import sys
import time
import uuid
from typing import TextIO

import msgspec

from schemas.errors import ErrorCode
from schemas.goals import (
    GOALS_MENU,
    GOALS_SESSION,
    GOALS_SESSION_OWNER,
    MenuBack,
    MenuChoose,
    MenuClose,
    MenuOpen,
    MenuRequest,
    MenuSubmit,
    MenuView,
)
from services.cli.client import CommandError, add_connection_arguments, connect, fail
from services.cli.exits import EXIT_OK, EXIT_USAGE
from services.cli.goal import follow, follow_to_end
from services.cli.menu_prompt import (
    ChoiceRefused,
    ReadLine,
    checking,
    dialogue,
    line_reader,
    refusal_text,
    sent_entry,
    terminal_reader,
)
from services.cli.render import menu_text, verdict_text
from services.runtime.bus import Bus, RequestError

NAME = "session"
HELP = "formulate a goal on the running goals service (follows the world); --submit runs it"
GOALS = "goals"
OFFER = "submit this goal to the robot?"
# How long a verdict is waited for beyond --timeout: the planner's check of a goal may
# wait behind a plan it is making (the service's own bound on a check is longer still).
VERDICT_WAIT_S = 120.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--choose",
        action="append",
        default=[],
        metavar="ENTRY",
        help="choose an entry by index or label (repeatable; no prompt then)",
    )
    parser.add_argument(
        "--submit",
        action="store_true",
        help="hand the complete goal to the executor and follow it (interactive: without asking)",
    )
    parser.add_argument("--id", default="", help="the goal's id (default: cli-<random hex>)")
    parser.add_argument(
        "--json", action="store_true", help="with --choose: print each menu as a JSON line"
    )
    add_connection_arguments(parser)


def run(args: argparse.Namespace) -> int:
    if args.json and not args.choose:
        return fail(NAME, CommandError("--json needs --choose (the interactive menu is text)", 2))
    try:
        bus = connect(args, NAME)
        with bus:
            return RemoteSession(bus, args.timeout).run(args)
    except CommandError as error:
        return fail(NAME, error)


class RemoteSession:
    """One menu session of the goals service, owned by this process (its owner token)."""

    def __init__(self, bus: Bus, timeout_s: float) -> None:
        self.bus = bus
        self.timeout_s = timeout_s
        self.session_id = f"cli-{uuid.uuid4().hex[:8]}"
        self.pushed: queue.Queue[MenuView] = queue.Queue()
        self.out: TextIO = sys.stdout

    def open(self) -> MenuView:
        """Open the session: its owner token, the views the service pushes, its first menu."""
        # The token first: the service closes the session when it goes, whatever happens.
        self.bus.declare_token(self.bus.key(GOALS_SESSION_OWNER, self.session_id))
        self.bus.subscribe(GOALS_MENU, lambda view, _key: self.pushed.put(view), self.session_id)
        return self.ask(MenuOpen(session_id=self.session_id))

    def run(self, args: argparse.Namespace) -> int:
        view = self.open()
        submitted = False
        try:
            if args.choose:
                view = self.scripted(view, args.choose, args.json)
            else:
                reader: ReadLine = (
                    terminal_reader() if sys.stdin.isatty() else line_reader(sys.stdin, self.out)
                )
                offer = "" if args.submit else OFFER
                chosen = dialogue(
                    view,
                    self,
                    reader,
                    self.out,
                    offer=offer,
                    latest=self.latest,
                    settle=self.settle,
                )
                if chosen is None:
                    print("no goal submitted", file=sys.stderr)
                    return EXIT_OK
                view = chosen
            if args.choose and not args.submit:
                return EXIT_OK  # scripted, to see the menus; interactive ends here with a yes
            if not view.complete or view.goal is None:
                if view.verdict is not None:  # stepped back from a goal proved impossible
                    raise CommandError(f"not submitted: {verdict_text(view.verdict)}", EXIT_USAGE)
                raise CommandError(f"the goal is not complete yet: {view.title}", EXIT_USAGE)
            goal_id = args.id or f"cli-{uuid.uuid4().hex[:8]}"
            events: queue.Queue[object] = queue.Queue()
            follow(self.bus, goal_id, events)
            try:
                self.ask(MenuSubmit(session_id=self.session_id, goal_id=goal_id))
            except ChoiceRefused as error:
                raise CommandError(str(error), EXIT_USAGE) from None
            submitted = True
            self.close()
            print(f"{goal_id} submitted: {view.title}", file=sys.stderr)
            return follow_to_end(NAME, goal_id, events, 0.0, args.json)
        finally:
            if not submitted:
                self.close()

    def scripted(self, view: MenuView, choices: list[str], as_json: bool) -> MenuView:
        self.show(view, as_json)
        for choice in choices:
            try:
                view = self.choose_at(view, choice)
            except ChoiceRefused as error:
                raise CommandError(refusal_text(error, view, choice).strip(), EXIT_USAGE) from None
            self.show(view, as_json)
        if checking(view):
            view = self.settle(view)
            self.show(view, as_json)
        return view

    def show(self, view: MenuView, as_json: bool) -> None:
        text = msgspec.json.encode(view).decode() if as_json else menu_text(view)
        print(text, file=self.out, flush=True)

    # --- the dialogue's backend --------------------------------------------------------
    def choose(self, entry: str) -> MenuView:
        return self.ask(MenuChoose(session_id=self.session_id, entry=entry))

    def choose_at(self, view: MenuView, typed: str) -> MenuView:
        return self.choose(sent_entry(view, typed))

    def back(self) -> MenuView:
        return self.ask(MenuBack(session_id=self.session_id))

    def latest(self, shown: MenuView) -> MenuView:
        """The newest view the service pushed since `shown`, if the world moved on."""
        newest = shown
        while True:
            try:
                view = self.pushed.get_nowait()
            except queue.Empty:
                return newest
            if view.revision > newest.revision and not view.closed:
                newest = view

    def settle(self, shown: MenuView) -> MenuView:
        """The session's view once the planner has judged the goal `shown` is checking;
        CommandError if no verdict comes in time. A pushed view that is not being checked
        wakes it up, and the service is asked for the session as it is then (an open of an
        open session returns it): pushes and replies may come in either order."""
        wait_s = self.timeout_s + VERDICT_WAIT_S
        deadline = time.monotonic() + wait_s
        view = self.ask(MenuOpen(session_id=self.session_id))
        while checking(view):
            try:
                pushed = self.pushed.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise CommandError(
                    f"the {GOALS} service gave no verdict on {shown.title} within {wait_s:g} s"
                ) from None
            if pushed.closed:
                raise CommandError(f"the {GOALS} service closed session {self.session_id}")
            if not checking(pushed):
                view = self.ask(MenuOpen(session_id=self.session_id))
        return view

    # --- requests ----------------------------------------------------------------------
    def ask(self, message: MenuRequest) -> MenuView:
        """The service's view after `message`; a refused choice raises ChoiceRefused,
        anything else that goes wrong a CommandError naming the service and the key."""
        try:
            reply: MenuView = self.bus.request(GOALS_SESSION, message, timeout_s=self.timeout_s)
        except RequestError as error:
            raise self._failure(error) from None
        return reply

    def _failure(self, error: RequestError) -> Exception:
        detail = error.reply.detail
        if not error.reply.service:  # no reply came: the bus itself gave up
            where = f"{self.bus.key(GOALS_SESSION)} via {getattr(self.bus, 'router', '?')}"
            return CommandError(f"no {GOALS} service answered on {where} ({detail})")
        match error.code:
            case ErrorCode.INVALID:
                return ChoiceRefused(detail)
            case ErrorCode.NOT_FOUND:
                return CommandError(
                    f"the {GOALS} service no longer has session {self.session_id} "
                    f"(restarted?): {detail}"
                )
            case _:
                return CommandError(f"{GOALS} refused ({error.code.value}): {detail}")

    def close(self) -> None:
        """Close the session; if the service cannot be told, the owner token going
        away when this process ends closes it."""
        with contextlib.suppress(CommandError, ChoiceRefused):
            self.ask(MenuClose(session_id=self.session_id))
