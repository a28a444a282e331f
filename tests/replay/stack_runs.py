"""Real runs of the closed-loop stack for replay tests, and the one that makes the committed
fixture (`python -m tests.replay.stack_runs` rewrites
recordings/fixtures/fetch-cup-disturbed.mcap with the code of this checkout)."""

from __future__ import annotations

import shutil
import signal
import sys
import tempfile
from pathlib import Path

from schemas.execution import GoalReached
from schemas.goals import PddlGoal
from tests.support.closed_loop import GoalWatcher, closed_loop_stack
from tests.support.net import client_bus
from tests.support.up import Up
from tests.support.waiting import wait_for

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "recordings" / "fixtures" / "fetch-cup-disturbed.mcap"
SHIPPED_PROBLEM = "{root}/domains/household/problems/fetch-cup.pddl"
DISTURBANCES = REPO / "domains" / "household" / "problems" / "fetch-cup.disturbances.toml"
SERVICES = 6


def household_stack(
    tmp_path: Path, problem: Path, disturbances: str = "", step_period_s: float = 0.005
) -> Path:
    """The closed-loop stack on `problem` instead of the fetch-cup problem: every service and
    the recorder's inputs name it."""
    stack = closed_loop_stack(tmp_path, disturbances, step_period_s)
    text = stack.read_text()
    assert text.count(SHIPPED_PROBLEM) >= 6, "the shipped stack no longer names its problem"
    stack.write_text(text.replace(SHIPPED_PROBLEM, str(problem)))
    return stack


def start(tmp_path: Path, stack: Path) -> Up:
    up = Up(tmp_path, stack, services=SERVICES)
    try:
        wait_for(up.all_ready, 90, "the stack's services ready")
    except AssertionError:
        output = up.output()
        up.close()
        raise AssertionError(output) from None
    return up


def stop(up: Up) -> None:
    up.process.send_signal(signal.SIGTERM)
    up.process.wait(30)
    up.close()


def record_fixture(out: Path = FIXTURE) -> None:
    """The paper's disturbed fetch-cup goal on the shipped closed-loop stack, in real time."""
    with tempfile.TemporaryDirectory(dir=REPO / "recordings", prefix=".fixture-") as tmp:
        tmp_path = Path(tmp)
        up = start(tmp_path, closed_loop_stack(tmp_path, DISTURBANCES.read_text(), 0.05))
        try:
            with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
                watcher = GoalWatcher(bus)
                watcher.submit("g1", PddlGoal(pddl="(= (position cup1) dining-table)"))
                end = wait_for(lambda: watcher.ended("g1"), 120, "the goal to end")
                assert isinstance(end, GoalReached), watcher.kinds("g1")
        finally:
            stop(up)
        (recording,) = up.recordings.glob("*.mcap")
        shutil.copyfile(recording, out)
    print(f"wrote {out} ({out.stat().st_size} bytes)", file=sys.stderr)


if __name__ == "__main__":
    record_fixture(Path(sys.argv[1]) if len(sys.argv) > 1 else FIXTURE)
