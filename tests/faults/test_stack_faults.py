"""Faults of the running closed-loop stack, from outside, on real processes: a stalled kb
or planner, the supervisor killed mid-goal, a full disk under the run folder, and a
corpus of forged and malformed requests. Each asserts that the goal ends within a bound
with the reason, and that nothing of the stack outlives it.

(Each service killed at three moments of the goal is `refplan bench faults`; the runs
that once replayed differently are test_replay_across_restarts.py.)
"""

from __future__ import annotations

import json
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from schemas.clock import CLOCK, Clock
from schemas.errors import ErrorCode, ErrorReply
from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    CancelGoal,
    GoalCancelled,
    GoalReached,
    SubmitGoal,
)
from schemas.plans import PLANNER_PLAN
from schemas.world import KB_UPDATE
from services.bench.faults_bench import GOAL, SERVICES, GoalFollower, derived_stack
from services.bench.running_stack import RunningStack, wait_until
from services.recorder.runs import open_run
from services.runtime.codec import decode
from tests.kb.tiny_disk import TinyDisk, mount_tiny_disk

pytestmark = [pytest.mark.integration, pytest.mark.slow]

GOAL_BOUND_S = 90.0


class Clocks:
    """The robot's clock as a client sees it: waits in robot steps, not in wall time."""

    def __init__(self) -> None:
        self.step = -1
        self._lock = threading.Lock()

    def on_clock(self, clock: Clock, _key: str) -> None:
        with self._lock:
            self.step = max(self.step, clock.step)

    def wait_steps(self, steps: int) -> None:
        with self._lock:
            target = self.step + steps
        wait_until(lambda: self.step >= target, 60, f"{steps} robot steps")


@pytest.fixture
def stack(tmp_path: Path) -> Iterator[RunningStack]:
    with (
        (tmp_path / "up.log").open("w") as log,
        RunningStack(derived_stack(tmp_path, 0.01), tmp_path, log) as up,
    ):
        up.wait_ready(len(SERVICES))
        yield up


def follow(up: RunningStack, goal_id: str) -> tuple[GoalFollower, Clocks]:
    follower, clocks = GoalFollower(goal_id), Clocks()
    up.bus().subscribe(EXECUTOR_EVENTS, follower.on_event)
    up.bus().subscribe(CLOCK, clocks.on_clock)
    return follower, clocks


def submit(up: RunningStack, goal_id: str) -> None:
    up.bus().request(EXECUTOR_GOAL, SubmitGoal(goal_id=goal_id, goal=GOAL), timeout_s=5)


def stop_and_check(up: RunningStack) -> None:
    up.stop()
    wait_until(lambda: not up.survivors(), 5, "every process of the run to exit")


def test_a_kb_stopped_mid_grasp_delays_the_goal_but_loses_nothing(stack: RunningStack) -> None:
    follower, clocks = follow(stack, "fetch")
    submit(stack, "fetch")
    wait_until(lambda: follower.started("grasp"), 30, "the grasp")
    stack.signal("kb", signal.SIGSTOP)
    clocks.wait_steps(300)  # 15 s of sim time with the kb frozen
    stack.signal("kb", signal.SIGCONT)
    end = wait_until(follower.end, GOAL_BOUND_S, "the goal to end")
    assert isinstance(end, GoalReached), [type(e.event).__name__ for e in follower.seen()]
    assert stack.services()["kb"].restarts == 0
    stop_and_check(stack)


def test_a_stopped_planner_leaves_the_executor_answering(stack: RunningStack) -> None:
    """While the planner is frozen, a cancel is answered at once (the executor never
    blocks on the planner); once it runs again, the next goal is reached."""
    first, clocks = follow(stack, "first")
    stack.signal("planner", signal.SIGSTOP)
    submit(stack, "first")
    clocks.wait_steps(50)
    stack.bus().request(EXECUTOR_GOAL, CancelGoal(goal_id="first"), timeout_s=2)
    assert isinstance(wait_until(first.end, 5, "the cancel"), GoalCancelled)
    second, _ = follow(stack, "second")
    submit(stack, "second")
    clocks.wait_steps(50)
    stack.signal("planner", signal.SIGCONT)
    end = wait_until(second.end, GOAL_BOUND_S, "the second goal to end")
    assert isinstance(end, GoalReached), [type(e.event).__name__ for e in second.seen()]
    stop_and_check(stack)


def test_a_supervisor_killed_mid_goal_leaves_no_process_and_a_readable_recording(
    stack: RunningStack,
) -> None:
    follower, _ = follow(stack, "fetch")
    submit(stack, "fetch")
    wait_until(lambda: follower.started("grasp"), 30, "the grasp")
    stack.process.kill()
    stack.process.wait(10)
    wait_until(lambda: not stack.survivors(), 5, "every service to exit with the supervisor")
    (first,) = (p for p in stack.recordings.glob("*.mcap") if ".part" not in p.name)
    topics = {m.channel.topic for m in open_run(first).messages}
    assert any(t.endswith("executor/events") for t in topics)


@pytest.fixture
def run_disk(tmp_path: Path) -> Iterator[TinyDisk]:
    """A 4 MiB tmpfs as the run's recordings folder (journals and recordings)."""
    yield from mount_tiny_disk(tmp_path / "run" / "recordings", size_kib=4096)


def test_a_full_disk_mid_goal_is_survived_and_recording_resumes(
    tmp_path: Path, run_disk: TinyDisk
) -> None:
    with (
        (tmp_path / "up.log").open("w") as log,
        RunningStack(derived_stack(tmp_path, 0.01), tmp_path / "run", log) as up,
    ):
        up.wait_ready(len(SERVICES))
        follower, clocks = follow(up, "fetch")
        submit(up, "fetch")
        wait_until(lambda: follower.started("approach"), 30, "the first step")
        run_disk.fill()
        clocks.wait_steps(100)
        run_disk.free()
        end = wait_until(follower.end, GOAL_BOUND_S, "the goal to end")
        assert isinstance(end, GoalReached), [type(e.event).__name__ for e in follower.seen()]
        assert all(s.restarts == 0 for s in up.services().values()), up.services()
        stop_and_check(up)
    (first,) = (p for p in up.recordings.glob("*.mcap") if ".part" not in p.name)
    recorded = [m for m in open_run(first).messages if m.channel.topic.endswith("executor/events")]
    assert any(b"GoalReached" in m.data for m in recorded), "recording resumed after the disk"


FORGED_UPDATES = [
    b"[" * 1000 + b"]" * 1000,  # nested 1,000 deep
    json.dumps({"add": [{"predicate": "x" * 10_000_000, "args": []}]}).encode(),
    json.dumps(
        {"stamp_ns": 9 * 10**18, "add": [{"predicate": "arm-empty", "args": ["omnirob"]}]}
    ).encode(),
    json.dumps({"add": [{"predicate": "connected", "args": ["pantry", "pantry"]}]}).encode(),
    json.dumps({"remove": [{"predicate": "position", "args": ["cup1", "shelf-left"]}]}).encode(),
    b"\xff\xfe not json",
]
FORGED_PLANS = [b"{}", b'{"goal": 3}', json.dumps({"time_limit_s": 1e300}).encode(), b"[" * 1000]
FORGED_GOALS = [b"", b'{"type": "SubmitGoal", "goal": {"kind": "wish"}}', b"null" * 1000]


def test_forged_and_malformed_requests_get_typed_errors_and_the_stack_goes_on(
    stack: RunningStack,
) -> None:
    """Each request of the corpus is sent as the service entitled to send it (so the
    access rules let it through) and must get a typed error reply, bounded in size; no
    service restarts, and afterwards the fetch goal is reached."""
    corpus = [
        ("skills", KB_UPDATE, FORGED_UPDATES),
        ("executor", PLANNER_PLAN, FORGED_PLANS),
        ("cli", EXECUTOR_GOAL, FORGED_GOALS),
    ]
    for user, topic, payloads in corpus:
        with stack.session_as(user, f"fuzz-{user}") as bus:
            key = bus.key(topic)
            for payload in payloads:
                answer = bus.request_raw(key, payload, timeout_s=10)
                assert answer is not None, f"{topic.path}: no reply to {payload[:60]!r}"
                ok, reply = answer
                assert not ok, f"{topic.path}: accepted {payload[:60]!r}"
                error = decode(reply, ErrorReply)
                assert error.code in (ErrorCode.MALFORMED, ErrorCode.INVALID), error
                assert len(reply) < 4096, f"{topic.path}: a {len(reply)}-byte error reply"
    assert all(s.restarts == 0 for s in stack.services().values()), stack.services()
    follower, _ = follow(stack, "fetch")
    submit(stack, "fetch")
    end = wait_until(follower.end, GOAL_BOUND_S, "the goal to end")
    assert isinstance(end, GoalReached), [type(e.event).__name__ for e in follower.seen()]
    stop_and_check(stack)
