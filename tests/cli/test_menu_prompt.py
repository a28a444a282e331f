"""The menu dialogue shared by `refplan menu` and `refplan session`, over a scripted
backend: numbers sent as the labels seen, the offer of a complete goal, world changes."""

from __future__ import annotations

import io

import msgspec

from schemas.goals import ActionGoal, ArgumentChoice, MenuEntry, MenuView
from services.cli.menu_prompt import ChoiceRefused, dialogue, line_reader, sent_entry
from services.cli.session import RemoteSession
from services.runtime.memory_bus import MemoryBus, MemoryNetwork

ACTIONS = MenuView(
    session_id="s1",
    revision=0,
    title="what should the robot do?",
    entries=(
        MenuEntry(label="drop", formula="", objects=(), kind="action"),
        MenuEntry(label="grasp", formula="", objects=(), kind="action"),
    ),
)
GOAL = ActionGoal(action="drop", arguments=(ArgumentChoice(objects=("cup1",), words="the cup"),))
DONE = msgspec.structs.replace(
    ACTIONS,
    title="drop: the cup",
    entries=(MenuEntry(label="back", formula="", objects=(), kind="back"),),
    complete=True,
    goal=GOAL,
)


class Backend:
    """Records what the dialogue sent; `drop` completes the goal."""

    def __init__(self) -> None:
        self.sent: list[str] = []

    def choose(self, entry: str) -> MenuView:
        self.sent.append(entry)
        if entry != "drop":
            raise ChoiceRefused(f"no such entry: {entry!r}")
        return DONE

    def back(self) -> MenuView:
        self.sent.append("<back>")
        return ACTIONS


def run(typed: str, offer: str = "submit?") -> tuple[MenuView | None, Backend, str]:
    backend, out = Backend(), io.StringIO()
    result = dialogue(ACTIONS, backend, line_reader(io.StringIO(typed), out), out, offer=offer)
    return result, backend, out.getvalue()


def test_a_number_is_sent_as_the_label_the_user_saw() -> None:
    assert sent_entry(ACTIONS, "0") == "drop" and sent_entry(ACTIONS, "grasp") == "grasp"
    assert sent_entry(ACTIONS, "7") == "7"  # not on the menu: the service says so
    twice = msgspec.structs.replace(ACTIONS, entries=ACTIONS.entries[:1] * 2)
    assert sent_entry(twice, "1") == "1"  # an ambiguous label: by index after all


def test_a_complete_goal_is_offered_and_can_be_taken_back() -> None:
    result, backend, out = run("0\nmaybe\nb\ndrp\ndrop\ny\n")
    assert result == DONE
    assert backend.sent == ["drop", "<back>", "drp", "drop"]
    assert out.count("submit? [y]es, [b]ack, [q]uit:") == 3
    assert "no such entry: 'drp'\n  did you mean drop?" in out
    assert "  goal: drop: the cup [cup1]" in out


def test_quitting_at_the_offer_or_at_the_end_of_input() -> None:
    assert run("0\nq\n")[0] is None
    assert run("0\n")[0] is None
    assert run("0\n", offer="")[0] == DONE  # no offer: the complete goal is returned


def test_a_pushed_view_of_a_later_revision_replaces_the_shown_one() -> None:
    with MemoryBus(MemoryNetwork()) as bus:
        session = RemoteSession(bus, 1.0)
        moved = msgspec.structs.replace(ACTIONS, revision=4, dropped=("action grasp",))
        for view in (ACTIONS, moved, msgspec.structs.replace(moved, revision=5, closed=True)):
            session.pushed.put(view)
        assert session.latest(ACTIONS) == moved  # the own echo and a closed view ignored
        assert session.latest(moved) is moved
