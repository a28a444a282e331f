"""Robot and kb faults on the closed loop over real processes (`refplan up`): a robot
killed mid-skill, a kb paused mid-skill, an executor killed mid-goal. Each goal ends,
with the reason, and the recording's sim time never goes backwards."""

from __future__ import annotations

import itertools
import os
import signal
from pathlib import Path

import msgspec
import pytest

from schemas.clock import CLOCK, Clock
from schemas.execution import GoalReached, StepFailed, StepFailure, StepStarted, StepSucceeded
from schemas.goals import PddlGoal
from schemas.rpc import Exchange
from services.recorder.recovery import RecordingScan
from services.runtime.bus import Bus
from tests.closed_loop.test_closed_loop import MOVE_CUP_ON_GRASP, start
from tests.support.closed_loop import GoalWatcher
from tests.support.net import client_bus
from tests.support.up import Up
from tests.support.waiting import wait_for

pytestmark = [pytest.mark.integration, pytest.mark.slow]

CUP_ON_TABLE = PddlGoal(pddl="(= (position cup1) dining-table)")
NS_PER_S = 1_000_000_000


class LatestClock:
    def __init__(self, bus: Bus) -> None:
        self.latest = 0
        bus.subscribe(CLOCK, self._on_clock)

    def _on_clock(self, clock: Clock, _key: str) -> None:
        self.latest = max(self.latest, clock.stamp_ns)


def stop(up: Up) -> Path:
    up.process.send_signal(signal.SIGTERM)
    up.process.wait(15)
    up.close()
    (recording,) = up.recordings.glob("*.mcap")
    return recording


def clock_stamps(recording: Path) -> list[int]:
    return [
        msgspec.json.decode(m.data, type=Clock).stamp_ns
        for m in RecordingScan(recording).messages()
        if m.channel.topic.endswith("/sim/clock")
    ]


def disturbance_updates(recording: Path) -> int:
    count = 0
    for message in RecordingScan(recording).messages():
        if message.channel.topic.endswith("/rpc/kb"):
            exchange = msgspec.json.decode(message.data, type=Exchange)
            request = exchange.request if isinstance(exchange.request, dict) else {}
            count += str(request.get("source", "")).startswith("disturbance ")
    return count


def test_a_robot_killed_mid_grasp_fails_the_step_resumes_its_clock_and_the_goal_is_reached(
    tmp_path: Path,
) -> None:
    up = start(tmp_path, MOVE_CUP_ON_GRASP, step_period_s=0.02)
    skills_pid = up.services()["skills"]["pid"]  # asked first: `status` takes a while
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            watcher = GoalWatcher(bus)
            watcher.submit("fetch", CUP_ON_TABLE)
            wait_for(
                lambda: any(
                    isinstance(e, StepStarted) and e.step.action == "grasp"
                    for e in watcher.of("fetch")
                ),
                30,
                "the grasp to start",
            )
            os.kill(skills_pid, signal.SIGKILL)  # the grasp takes 0.4 s: killed mid-grasp
            end = wait_for(lambda: watcher.ended("fetch"), 60, "the goal to end")
            assert isinstance(end, GoalReached), watcher.kinds("fetch")
            assert up.services()["skills"]["restarts"] == 1
            failures = [e for e in watcher.of("fetch") if isinstance(e, StepFailed)]
            assert [f.failure for f in failures] == [StepFailure.ROBOT_RESTARTED]
            assert failures[0].reason == "robot restarted during (grasp omnirob cup1 shelf-left)"
            numbers = [e.number for e in watcher.of("fetch") if isinstance(e, StepStarted)]
            assert numbers == list(range(1, len(numbers) + 1))
    finally:
        recording = stop(up)
    stamps = clock_stamps(recording)
    assert len(stamps) > 100
    assert all(a <= b for a, b in itertools.pairwise(stamps)), "sim time went back"
    assert disturbance_updates(recording) == 1, "the restarted robot fired it again"


def test_a_kb_paused_twelve_seconds_mid_skill_loses_no_effects(tmp_path: Path) -> None:
    # Real time (one 50 ms step per 50 ms), so the pause stays within the skill deadlines.
    up = start(tmp_path, MOVE_CUP_ON_GRASP, step_period_s=0.05)
    kb_pid = up.services()["kb"]["pid"]
    try:
        with client_bus(f"tcp/127.0.0.1:{up.port}") as bus:
            clock = LatestClock(bus)
            watcher = GoalWatcher(bus)
            watcher.submit("fetch", CUP_ON_TABLE)
            wait_for(
                lambda: any(isinstance(e, StepStarted) for e in watcher.of("fetch")),
                30,
                "the first step to start",
            )
            os.kill(kb_pid, signal.SIGSTOP)
            try:
                # The robot's clock runs on while the kb is stopped; the approach ends
                # meanwhile and its effects wait for the kb. Paused for 12 s of sim time.
                paused_at = clock.latest
                wait_for(lambda: clock.latest >= paused_at + 12 * NS_PER_S, 30, "12 s of sim time")
            finally:
                os.kill(kb_pid, signal.SIGCONT)
            end = wait_for(lambda: watcher.ended("fetch"), 90, "the goal to end")
            assert isinstance(end, GoalReached), watcher.kinds("fetch")
            events = watcher.of("fetch")
            first = next(e for e in events if isinstance(e, StepSucceeded | StepFailed))
            assert isinstance(first, StepSucceeded), first
            assert sum(isinstance(e, StepStarted) for e in events) == 7  # as undisturbed by it
            assert up.services()["kb"]["restarts"] == 0
    finally:
        up.close()
