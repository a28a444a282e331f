"""Replies between rebuilt services are held to their recorded place in the feed."""

from __future__ import annotations

import threading

from services.replay.gate import ReplyGate


def _ask(gate: ReplyGate, identity: str, done: list[str]) -> threading.Thread:
    thread = threading.Thread(
        target=lambda: (gate.wait(identity, "executor", on_dispatcher=False), done.append(identity))
    )
    thread.start()
    return thread


def test_a_recorded_reply_waits_for_the_feed_to_reach_it() -> None:
    gate = ReplyGate(["plan g1@0"])
    done: list[str] = []
    thread = _ask(gate, "plan g1@0", done)
    while gate.held_in_background["executor"] == 0:
        thread.join(0.001)
    assert done == []  # held: the feed has not reached the recorded exchange
    gate.reach("plan g1@0")
    assert gate.held_in_background["executor"] == 0  # released at once, for `settled`
    thread.join(5)
    assert done == ["plan g1@0"]


def test_a_reply_the_feed_already_passed_or_never_recorded_goes_at_once() -> None:
    gate = ReplyGate(["plan g1@0"])
    gate.reach("plan g1@0")
    gate.wait("plan g1@0", "executor", on_dispatcher=True)  # the feed is ahead of it
    gate.wait("plan g2@0", "executor", on_dispatcher=True)  # not in the recording


def test_the_end_of_the_feed_lets_every_held_reply_go() -> None:
    gate = ReplyGate(["plan g1@0"])
    done: list[str] = []
    thread = _ask(gate, "plan g1@0", done)
    while gate.held_in_background["executor"] == 0:
        thread.join(0.001)
    gate.open_all()
    thread.join(5)
    assert done == ["plan g1@0"]
