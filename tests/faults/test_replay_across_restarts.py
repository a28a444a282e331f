"""Decision replay is the same across restarts: one kill -9 of each kind the fault campaign
found replay fragile under, on the real closed-loop stack (`services.bench.faults_bench`).

- recorder at grasp: the run is split into parts, the second starting with what the
  restarted recorder fetched from the publishers' caches, publisher by publisher;
- goals at approach: nothing replayed restarts, so only replay's own placing of the first
  plan reply among the clock ticks is tried;
- skills at grasp: the robot goes away and comes back; the executor fails the step it ran;
- executor at grasp: a new executor process takes the goal up from the run's folder, with
  new skill ids.

Each run must reach the goal, leave no process behind, record every execution event and
replay to the same decisions.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from services.bench.faults_bench import Moment, run_fault

pytestmark = [pytest.mark.integration, pytest.mark.slow]

CASES = [
    ("recorder", Moment.GRASP),
    ("goals", Moment.APPROACH),
    ("skills", Moment.GRASP),
    ("executor", Moment.GRASP),
]


@pytest.mark.parametrize(("victim", "moment"), CASES, ids=[f"{v}@{m.value}" for v, m in CASES])
def test_decision_replay_is_the_same_after_a_kill(
    victim: str, moment: Moment, tmp_path: Path
) -> None:
    run = run_fault(victim, moment, tmp_path)
    assert run.killed, f"the goal ended before the {moment.value} moment"
    assert run.outcome == "reached", run
    assert run.survivors == ()
    assert run.events_missing == 0
    assert run.replay == "same", f"replay of {tmp_path / 'recordings'}: {run.replay}"
