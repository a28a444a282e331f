"""The fault campaign: every service of the closed-loop stack killed at three moments of
the paper's disturbed fetch goal, and what the system made of it.

For each victim and moment, a fresh refplan up of the shipped closed-loop stack (the
symbolic robot, its clock sped up by --step-period-s, the paper's disturbance: the cup is
moved to the other shelf as the grasp starts) gets the goal "the cup on the dining
table". When the moment comes, the victim is killed with SIGKILL; the supervisor restarts
it. Moments: approach (the first step, driving to the left shelf, starts), grasp
(the grasp starts, as the disturbance fires), carry (the robot starts to drive to the
kitchen with the cup).

Per run:
  ready_again_s     kill to the victim's liveliness token back (wall seconds)
  outcome           reached, failed (with the reason) or none (no end within the bound)
  goal_wall_s       submission to the goal's end
  steps             steps started (5 planned; the disturbance costs 2)
  survivors         processes of the run alive after the stack was stopped (none, ideally)
  events_missing    execution events the client saw that the recording lacks
  replay            same, different, or why it could not replay (refplan replay)
"""

from __future__ import annotations

import enum
import signal
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import msgspec

from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    StepStarted,
    SubmitGoal,
)
from schemas.goals import PddlGoal
from services.bench.errors import BenchError
from services.bench.running_stack import RunningStack, wait_until
from services.pddl import PddlError
from services.recorder.errors import RecorderError
from services.recorder.runs import open_run
from services.replay.decisions import replay_decisions
from services.replay.errors import ReplayError
from services.supervisor.stack import dump_stack, load_stack, with_arguments

REPO = Path(__file__).resolve().parents[2]
SHIPPED_STACK = REPO / "deploy" / "stacks" / "closed-loop.toml"
SERVICES = ("recorder", "kb", "goals", "planner", "skills", "executor")
GOAL = PddlGoal(pddl="(= (position cup1) dining-table)")
GOAL_ID = "fetch"
DEFAULT_STEP_PERIOD_S = 0.01
GOAL_BOUND_S = 90.0  # a goal must end (reached or failed) within this after submission
EXIT_BOUND_S = 5.0  # after the stack stopped, nothing of it may live longer


class Moment(enum.Enum):
    APPROACH = "approach"
    GRASP = "grasp"
    CARRY = "carry"


# The action whose first start marks the moment.
MOMENT_ACTION = {Moment.APPROACH: "approach", Moment.GRASP: "grasp", Moment.CARRY: "move"}


@dataclass(frozen=True)
class FaultRun:
    victim: str
    moment: str
    killed: bool  # the moment came before the goal ended
    ready_again_s: float | None
    outcome: str
    reason: str
    goal_wall_s: float | None
    steps: int
    survivors: tuple[str, ...]
    events_missing: int
    replay: str


class GoalFollower:
    """The execution events of one goal as a client receives them."""

    def __init__(self, goal_id: str) -> None:
        self.goal_id = goal_id
        self.events: list[ExecutionEvent] = []
        self._lock = threading.Lock()

    def on_event(self, event: ExecutionEvent, _key: str) -> None:
        if event.goal_id == self.goal_id:
            with self._lock:
                self.events.append(event)

    def seen(self) -> list[ExecutionEvent]:
        with self._lock:
            return list(self.events)

    def end(self) -> GoalReached | GoalFailed | GoalCancelled | None:
        for event in self.seen():
            if isinstance(event.event, GoalReached | GoalFailed | GoalCancelled):
                return event.event
        return None

    def started(self, action: str) -> bool:
        return any(
            isinstance(e.event, StepStarted) and e.event.step.action == action for e in self.seen()
        )


def derived_stack(folder: Path, step_period_s: float) -> Path:
    """The shipped closed-loop stack with the robot's clock at `step_period_s` per step."""
    stack = with_arguments(
        load_stack(SHIPPED_STACK), {"skills": ["--step-period-s", f"{step_period_s:g}"]}
    )
    path = folder / "closed-loop.toml"
    path.write_text(dump_stack(stack))
    return path


def run_fault(
    victim: str,
    moment: Moment,
    folder: Path,
    step_period_s: float = DEFAULT_STEP_PERIOD_S,
    fault: signal.Signals = signal.SIGKILL,
) -> FaultRun:
    """One run of the campaign in `folder` (its stack, log and recording stay there)."""
    if victim not in SERVICES:
        raise BenchError(f"unknown service {victim!r} (known: {', '.join(SERVICES)})")
    folder.mkdir(parents=True, exist_ok=True)
    stack_file = derived_stack(folder, step_period_s)
    follower = GoalFollower(GOAL_ID)
    ready_again_s = goal_wall_s = None
    killed = False
    with (folder / "up.log").open("w") as log, RunningStack(stack_file, folder, log) as up:
        up.wait_ready(len(SERVICES))
        bus = up.bus()
        bus.subscribe(EXECUTOR_EVENTS, follower.on_event)
        submitted = time.monotonic()
        bus.request(EXECUTOR_GOAL, SubmitGoal(goal_id=GOAL_ID, goal=GOAL), timeout_s=10)
        action = MOMENT_ACTION[moment]
        wait_until(
            lambda: follower.started(action) or follower.end() is not None,
            GOAL_BOUND_S,
            f"the {moment.value} moment",
        )
        if follower.end() is None:
            up.signal(victim, fault)
            killed = True
            ready_again_s = up.wait_restarted(victim, restarts=1)
        try:
            wait_until(follower.end, GOAL_BOUND_S, "the goal to end")
            goal_wall_s = time.monotonic() - submitted
        except BenchError:
            pass
        up.stop()
        survivors = _survivors_after(up.survivors, EXIT_BOUND_S)
        recordings = up.recordings
    end = follower.end()
    return FaultRun(
        victim=victim,
        moment=moment.value,
        killed=killed,
        ready_again_s=ready_again_s,
        outcome=_outcome(end),
        reason=end.reason if isinstance(end, GoalFailed) else "",
        goal_wall_s=goal_wall_s,
        steps=sum(isinstance(e.event, StepStarted) for e in follower.seen()),
        survivors=tuple(survivors),
        events_missing=_events_missing(recordings, follower.seen()),
        replay=_replay(recordings),
    )


def run(
    victims: list[str],
    moments: list[Moment],
    folder: Path,
    step_period_s: float = DEFAULT_STEP_PERIOD_S,
    progress: Callable[[str], None] = lambda _line: None,
) -> list[dict[str, Any]]:
    """The campaign: one `run_fault` per victim and moment, as rows."""
    rows = []
    for victim in victims:
        for moment in moments:
            progress(f"{victim} killed at {moment.value} ...")
            result = run_fault(victim, moment, folder / f"{victim}-{moment.value}", step_period_s)
            progress(
                f"{victim} at {moment.value}: ready again in {result.ready_again_s or 0:.2f} s, "
                f"{result.outcome}, replay {result.replay}"
            )
            rows.append(asdict(result))
    return rows


def _outcome(end: object) -> str:
    match end:
        case GoalReached():
            return "reached"
        case GoalFailed():
            return "failed"
        case GoalCancelled():
            return "cancelled"
    return "none"


def _survivors_after(survivors: Callable[[], list[str]], bound_s: float) -> list[str]:
    deadline = time.monotonic() + bound_s
    while (left := survivors()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


def _first_part(recordings: Path) -> Path | None:
    parts = sorted(p for p in recordings.glob("*.mcap") if ".part" not in p.name)
    return parts[0] if parts else None


def _events_missing(recordings: Path, seen: list[ExecutionEvent]) -> int:
    """How many of the events the client saw are not in the recording (all, if there is
    no readable recording)."""
    first = _first_part(recordings)
    if first is None:
        return len(seen)
    try:
        run = open_run(first)
    except RecorderError:
        return len(seen)
    recorded: Counter[bytes] = Counter()
    for message in run.messages:
        if message.channel.topic.endswith(EXECUTOR_EVENTS.path):
            recorded[_canonical(msgspec.json.decode(message.data, type=ExecutionEvent))] += 1
    wanted = Counter(_canonical(e) for e in seen)
    return sum((wanted - recorded).values())


def _canonical(event: ExecutionEvent) -> bytes:
    return msgspec.json.encode(event)


def _replay(recordings: Path) -> str:
    first = _first_part(recordings)
    if first is None:
        return "no recording"
    try:
        result = replay_decisions(first)
    except (ReplayError, RecorderError, PddlError) as error:
        return f"error: {error}"
    return "same" if result.same else "different"
