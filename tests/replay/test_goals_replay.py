"""Decision replay of the goals service's verification: a run of the closed-loop stack on
the lamps world (real processes, Zenoh, Fast Downward) in which one session is led to a
goal no plan achieves (refused, stepped back from, its entry marked) and then submits an
achievable one, re-decided from its recording: the same refusals, the same plan."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.pddl import load_domain, parse_problem
from services.replay.decisions import replay_decisions
from tests.replay.stack_runs import start, stop
from tests.support.closed_loop import closed_loop_stack

pytestmark = pytest.mark.integration

DATA = Path(__file__).resolve().parents[1] / "goals_service" / "data"
SHIPPED_DOMAIN = "{root}/domains/household/domain.pddl"
SHIPPED_PROBLEM = "{root}/domains/household/problems/fetch-cup.pddl"
VOCABULARY_INPUT = '"--input", "vocabulary={root}/domains/household/vocabulary.toml"'


def lamps_stack(tmp_path: Path) -> Path:
    """The closed-loop stack on the lamps world (no vocabulary: its names are its words)."""
    stack = closed_loop_stack(tmp_path, "", 0.005)
    text = stack.read_text()
    assert VOCABULARY_INPUT in text, "the shipped recorder no longer records the vocabulary"
    text = text.replace(", " + VOCABULARY_INPUT, "")
    text = text.replace(SHIPPED_DOMAIN, str(DATA / "lamps-domain.pddl"))
    text = text.replace(SHIPPED_PROBLEM, str(DATA / "lamps-problem.pddl"))
    assert "household" not in text, text
    stack.write_text(text)
    return stack


def test_a_run_with_a_goal_proved_impossible_replays_to_the_same_decisions(
    tmp_path: Path,
) -> None:
    up = start(tmp_path, lamps_stack(tmp_path))
    chosen = ["--choose", "photograph", "--choose", "red", "--choose", "green"]
    try:
        impossible = up.cli("session", *chosen, "--choose", "blue", "--submit", "--id", "g0")
        assert impossible.returncode == 2, impossible.stderr
        assert "not submitted: impossible" in impossible.stderr
        marked = up.cli("session", *chosen, "--choose", "blue")
        assert marked.returncode == 2 and "proved impossible" in marked.stderr, marked.stderr
        done = up.cli("session", *chosen, "--choose", "green", "--submit", "--id", "g1")
        assert done.returncode == 0, done.stderr + up.output()
        assert "g1 reached" in done.stdout, done.stdout
    finally:
        stop(up)
    (recording,) = up.recordings.glob("*.mcap")
    result = replay_decisions(recording)
    assert result.same, (result.replies_differ, result.diverged, result.replayed)
    assert "goals" in result.services
    assert [p.goal_id for p in result.replayed] == ["g1"]
    assert result.replayed[0].steps[-1] == ("photograph", ("red", "green", "green"))
    # Every menu request of the three sessions, refusals included, was fed and answered
    # as recorded; the executor took the submitted goal where it took it in the run.
    assert result.fed["goals/session"] >= 3 * 5
    assert result.fed["executor/goal"] == 1

    # With a third battery the three lamps can be lit: replayed in that world, the goals
    # service lets the second session take the entry the recorded one refused.
    text = (DATA / "lamps-problem.pddl").read_text()
    text = text.replace("b1 b2 - battery", "b1 b2 b3 - battery")
    text = text.replace("(charged b2)", "(charged b2) (charged b3)")
    assert "(charged b3)" in text
    other = replay_decisions(
        recording, parse_problem(text, load_domain(DATA / "lamps-domain.pddl"))
    )
    assert not other.same
    assert any("goals/session" in d and "refused" in d for d in other.replies_differ), other
