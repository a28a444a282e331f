"""The done-when of self-describing recordings: a run of the closed-loop stack on a
generated 40-object household (real processes, Fast Downward, Zenoh) with a cancelled goal,
a kill -9 of the recorder (the run goes on in a second part file) and a second goal is
replayed by `refplan replay FILE` with no flags: every input read, the same plans."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from schemas.execution import (
    EXECUTOR_GOAL,
    CancelGoal,
    ExecutionEvent,
    GoalCancelled,
    GoalReached,
    StepSucceeded,
)
from schemas.goals import Goal, PddlGoal
from schemas.skills import SIM_SKILL_EVENTS, SkillEvent, SkillStatus
from services.recorder.recovery import RecordingScan
from services.runtime.codec import DecodeError, decode
from services.scenarios import household
from tests.replay.stack_runs import household_stack, start, stop
from tests.support.closed_loop import GoalWatcher
from tests.support.net import client_bus
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

OBJECTS, SEED = 40, 11
STEP_PERIOD_S = 0.02  # a skill of 20 steps takes 0.4 s: time to cancel one mid-way


def _goals(problem_text: str) -> tuple[Goal, Goal]:
    """A cup to the dining table and a glass to the couch table, each from elsewhere."""
    positions = dict(
        line.strip()[len("(= (position ") : -1].split(") ")
        for line in problem_text.splitlines()
        if line.strip().startswith("(= (position ")
    )
    cup = next(o for o, at in positions.items() if o.startswith("cup") and at != "dining-table")
    glass = next(o for o, at in positions.items() if o.startswith("glass") and at != "couch-table")
    return (
        PddlGoal(pddl=f"(= (position {cup}) dining-table)"),
        PddlGoal(pddl=f"(= (position {glass}) couch-table)"),
    )


class SkillEvents:
    """Every skill event the robot published, as a subscriber of the live run saw them."""

    def __init__(self) -> None:
        self.events: list[SkillEvent] = []
        self._lock = threading.Lock()

    def __call__(self, event: SkillEvent, _key: str) -> None:
        with self._lock:
            self.events.append(event)

    def count(self) -> int:
        with self._lock:
            return len(self.events)


def _recorded(path: Path, event_type: type) -> bool:
    """Whether the part at `path` already holds an execution event of `event_type` (read as
    a file cut short, i.e. up to its last complete chunk)."""
    for message in RecordingScan(path).messages():
        if message.channel.topic.endswith("/executor/events"):
            try:
                event = decode(message.data, ExecutionEvent)
            except DecodeError:
                continue
            if isinstance(event.event, event_type):
                return True
    return False


def _kill_recorder_and_wait_for_its_restart(up: Up) -> None:
    recorder = up.services()["recorder"]
    os.kill(recorder["pid"], signal.SIGKILL)
    wait_for(
        lambda: up.services().get("recorder", {}).get("restarts") == 1 and up.all_ready(),
        60,
        "the recorder restarted and ready",
    )


def test_a_cancelled_goal_a_recorder_restart_and_a_second_goal_replay_the_same(
    tmp_path: Path,
) -> None:
    problem = tmp_path / f"household-{OBJECTS}-{SEED}.pddl"
    gen = [sys.executable, "-m", "services.cli.main", "gen", "household"]
    gen += ["--objects", str(OBJECTS), "--seed", str(SEED), "--out", str(problem)]
    subprocess.run(gen, check=True, capture_output=True, timeout=60)
    first_goal, second_goal = _goals(problem.read_text())
    assert household.generate(OBJECTS, SEED).to_pddl() == problem.read_text()

    up = start(tmp_path, household_stack(tmp_path, problem, step_period_s=STEP_PERIOD_S))
    skill_events = SkillEvents()
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            bus.subscribe(SIM_SKILL_EVENTS, skill_events)
            watcher = GoalWatcher(bus)
            watcher.submit("a", first_goal)
            wait_for(
                lambda: any(isinstance(e, StepSucceeded) for e in watcher.of("a")),
                60,
                "the first step of goal a done",
            )
            bus.request(EXECUTOR_GOAL, CancelGoal(goal_id="a"), timeout_s=10)
            end = wait_for(lambda: watcher.ended("a"), 30, "goal a to end")
            assert isinstance(end, GoalCancelled), watcher.kinds("a")
            wait_for(
                lambda: any(
                    e.status is SkillStatus.FAILED and "cancel" in e.reason
                    for e in skill_events.events
                ),
                30,
                "the cancelled skill's end",
            )
            (first_part,) = up.recordings.glob("*.mcap")
            # Killed, the recorder loses its open chunk: kill it once goal a is on disk.
            wait_for(lambda: _recorded(first_part, GoalCancelled), 30, "goal a recorded")
            _kill_recorder_and_wait_for_its_restart(up)

            watcher.submit("b", second_goal)
            end = wait_for(lambda: watcher.ended("b"), 120, "goal b to end")
            assert isinstance(end, GoalReached), watcher.kinds("b")
            live_skill_events = skill_events.count()
    finally:
        stop(up)

    parts = sorted(p.name for p in up.recordings.glob("*.mcap"))
    assert len(parts) == 2 and parts[1] == parts[0].replace(".mcap", ".part2.mcap"), parts
    done = subprocess.run(
        [sys.executable, "-m", "services.cli.main", "replay", str(first_part), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(done.stdout)
    assert report["same"], report
    assert {p["goal_id"] for p in report["recorded"]} == {"a", "b"}
    assert report["recorded"] == report["replayed"]
    # Every input read: the goal, its cancel and the second goal; every skill event the
    # robot published; nothing recorded that replay could not read.
    assert report["fed"]["executor/goal"] == 3
    assert report["fed"]["sim/skill/events"] == live_skill_events
    assert report["fed"]["kb/update"] > 0
    assert not report["unread"] and not report["diverged"] and not report["replies_differ"]
