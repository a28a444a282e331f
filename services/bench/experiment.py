"""One run of an experiment scenario, end to end, as a user would run it.

`refplan up` of the scenario's stack (its files put in: `experiment_stack`) in a child
process, on a free port, recording to `recordings`; once every service is ready, the goal
goes in as the scenario gives it (the menu path through the goals service's session,
as `refplan session --choose ... --submit`, or PDDL straight to the executor); the
disturbances happen as the simulation's script says; the run ends when the goal ends,
or is cancelled when the scenario's sim-time limit passes, or given up when the sim
clock stops for `STALL_WALL_S` of wall time. Then the stack stops, and what happened is
read from the recording (`experiment_figures`). The wall clock only bounds waits and
measures; nothing is decided from it.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from schemas.clock import CLOCK, Clock
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL, CancelGoal, SubmitGoal
from schemas.goals import GOALS_MENU, GOALS_SESSION_OWNER, MenuOpen, MenuSubmit, PddlGoal
from services.bench.errors import BenchError
from services.bench.experiment_figures import RunFigures, run_figures
from services.bench.experiment_stack import StackFiles, derive_stack
from services.bench.faults_bench import GoalFollower
from services.bench.running_stack import RunningStack, wait_until
from services.bench.stats import percentile
from services.cli.client import CommandError
from services.cli.menu_prompt import ChoiceRefused, checking, refusal_text
from services.cli.render import event_text
from services.cli.session import RemoteSession
from services.recorder.errors import RecorderError
from services.recorder.runs import open_run
from services.runtime.bus import RequestError
from services.runtime.config import ConfigError
from services.scenarios.experiment import Scenario
from services.supervisor.stack import load_stack
from services.world.disturbance_script import load_script
from services.world.scene import load_scene

# Each service's start-up bound in a run: SAPIEN takes 7-14 s on an idle machine (NOTES)
# and passed the stack's 60 s with 12 processes busy on the 2 cores.
SERVICE_READY_S = 180.0
READY_S = 400.0  # the whole stack (services start one after another where they depend)
STALL_WALL_S = 30.0  # the sim clock did not move for this long: the run is given up
CANCEL_S = 10.0
REQUEST_S = 10.0


class ScenarioRefused(BenchError):
    """The goal was refused before it ran (a menu label not on the menu, a bad goal)."""


@dataclass(frozen=True)
class ExperimentRun:
    scenario: str
    run_id: str
    recording: Path
    log: Path
    figures: RunFigures
    ended_by: str  # "goal" (it ended), "sim limit" (cancelled), "stalled clock"
    run_wall_s: float  # refplan up started to stopped, SAPIEN's start-up included


def stack_files(
    scenario: Scenario, scene: Path | None = None, rate: str | None = None
) -> StackFiles:
    """The files a run of `scenario` starts from, all read and checked first (ConfigError
    naming the file, the key and the value); `scene` in place of the scenario's."""
    scene_path = scene or scenario.scene
    loaded = load_scene(scene_path)
    if scenario.disturbances is not None:
        load_script(scenario.disturbances)
    load_stack(scenario.stack)
    return StackFiles(
        scene=scene_path,
        domain=(scene_path.parent / loaded.spec.domain).resolve(),
        problem=(scene_path.parent / loaded.spec.problem).resolve(),
        disturbances=scenario.disturbances,
        rate=rate,
        ready_timeout_s=SERVICE_READY_S,
    )


class _Clock:
    """The latest sim time seen, and when (wall) it last moved."""

    def __init__(self) -> None:
        self.stamp_ns = 0
        self.moved = time.monotonic()
        self._lock = threading.Lock()

    def on_tick(self, tick: Clock, _key: str) -> None:
        with self._lock:
            if tick.stamp_ns > self.stamp_ns:
                self.stamp_ns = tick.stamp_ns
                self.moved = time.monotonic()

    def now(self) -> tuple[int, float]:
        with self._lock:
            return self.stamp_ns, time.monotonic() - self.moved


def run_experiment(
    scenario: Scenario,
    recordings: Path,
    *,
    files: StackFiles,
    goal_id: str = "",
    progress: Callable[[str], None] = lambda _line: None,
) -> ExperimentRun:
    """Run `scenario` once with `files` (see `stack_files`); its recording and log stay
    in `recordings`. BenchError when the stack does not start or the goal is refused."""
    goal_id = goal_id or f"{scenario.name}-{uuid.uuid4().hex[:6]}"
    recordings.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="refplan-run-") as work:
        folder = Path(work)
        stack_file = derive_stack(scenario.stack, files, folder)
        count = len(load_stack(stack_file).services)
        log_path = folder / "up.log"
        started = time.monotonic()
        with log_path.open("w") as log, RunningStack(stack_file, folder, log, recordings) as up:
            try:
                info = up.info(READY_S)
                progress(f"run {info.run_id}: starting {count} services of {stack_file.stem}")
                up.wait_ready(count, READY_S)
            except BenchError as error:
                raise BenchError(f"the stack did not start: {error}\n{_tail(log_path)}") from None
            progress("all services ready; submitting the goal")
            bus = up.bus()
            follower = GoalFollower(goal_id)
            clock = _Clock()
            bus.subscribe(EXECUTOR_EVENTS, follower.on_event)
            bus.subscribe(CLOCK, clock.on_tick)
            try:
                _submit(up, scenario, goal_id, progress)
                submitted_ns = clock.now()[0]
                ended_by = _wait_for_end(
                    up, scenario, goal_id, follower, clock, submitted_ns, progress
                )
            except KeyboardInterrupt:
                progress("interrupted: stopping the stack (its recording is kept)")
                up.stop()
                raise
            up.stop()
        run_wall_s = time.monotonic() - started
        kept_log = recordings / info.run_id / "up.log"  # the run folder outlives the stack
        kept_log.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(log_path, kept_log)
    recording = recordings / f"{info.run_id}.mcap"
    try:
        figures = run_figures(open_run(recording), goal_id)
    except RecorderError as error:
        raise BenchError(f"the run's recording cannot be read: {error}") from None
    return ExperimentRun(
        scenario.name, info.run_id, recording, kept_log, figures, ended_by, run_wall_s
    )


def _tail(log_path: Path, lines: int = 15) -> str:
    """The last lines the supervisor and the services wrote (why a start failed)."""
    text = log_path.read_text(errors="replace").splitlines()[-lines:]
    return "\n".join(f"  | {line}" for line in text) or "  (the log is empty)"


def _submit(
    up: RunningStack, scenario: Scenario, goal_id: str, progress: Callable[[str], None]
) -> None:
    bus = up.bus()
    if scenario.pddl:
        try:
            bus.request(
                EXECUTOR_GOAL,
                SubmitGoal(goal_id=goal_id, goal=PddlGoal(pddl=scenario.pddl)),
                timeout_s=REQUEST_S,
            )
        except RequestError as error:
            raise ScenarioRefused(f"the executor refused the goal: {error.reply.detail}") from None
        progress(f"{goal_id}: submitted {scenario.pddl}")
        return
    session = RemoteSession(bus, REQUEST_S)
    try:
        bus.declare_token(bus.key(GOALS_SESSION_OWNER, session.session_id))
        # The planner's verdict on the goal comes on the session's menu (settle waits).
        bus.subscribe(GOALS_MENU, lambda view, _key: session.pushed.put(view), session.session_id)
        view = session.ask(MenuOpen(session_id=session.session_id))
        for label in scenario.menu:
            try:
                view = session.choose_at(view, label)
            except ChoiceRefused as error:
                text = refusal_text(error, view, label).strip()
                raise ScenarioRefused(f"{scenario.path}: `$.goal.menu`: {text}") from None
        if checking(view):  # the goals service submits a goal only once it is judged
            view = session.settle(view)
        if not view.complete:
            raise ScenarioRefused(
                f"{scenario.path}: `$.goal.menu` = {list(scenario.menu)!r} does not complete "
                f"a goal (the menu is at: {view.title})"
            )
        session.ask(MenuSubmit(session_id=session.session_id, goal_id=goal_id))
    except (CommandError, ChoiceRefused) as error:
        raise ScenarioRefused(str(error)) from None
    finally:
        session.close()
    progress(f"{goal_id}: submitted from the menus: {view.title}")


def _wait_for_end(
    up: RunningStack,
    scenario: Scenario,
    goal_id: str,
    follower: GoalFollower,
    clock: _Clock,
    submitted_ns: int,
    progress: Callable[[str], None],
) -> str:
    limit_ns = submitted_ns + round(scenario.sim_s * 1e9)
    reported = 0

    def over() -> str | None:
        nonlocal reported
        seen = follower.seen()
        for event in seen[reported:]:
            progress(f"{event.stamp_ns / 1e9:7.2f} s  {event_text(event)}")
        reported = len(seen)
        if follower.end() is not None:
            return "goal"
        stamp_ns, still_s = clock.now()
        if stamp_ns > limit_ns:
            return "sim limit"
        if still_s > STALL_WALL_S:
            return "stalled clock"
        return None

    ended_by = wait_until(over, float("inf"), "the goal to end")
    for event in follower.seen()[reported:]:  # those that came with the end
        progress(f"{event.stamp_ns / 1e9:7.2f} s  {event_text(event)}")
    if ended_by != "goal":
        progress(f"{goal_id}: {ended_by}; cancelling it")
        try:
            up.bus().request(EXECUTOR_GOAL, CancelGoal(goal_id=goal_id), timeout_s=REQUEST_S)
            wait_until(follower.end, CANCEL_S, "the cancelled goal to end")
        except (RequestError, BenchError) as error:
            progress(f"{goal_id}: the cancel did not go through: {error}")
    return ended_by


def outcome_fields(run: ExperimentRun) -> dict[str, Any]:
    """The outcome of a run as `refplan run` prints it (and `refplan bench loop` lists)."""
    figures = run.figures
    errors = list(figures.perception_errors_mm)
    p95 = percentile(errors, 95)
    return {
        "scenario": run.scenario,
        "run_id": run.run_id,
        "outcome": figures.outcome,
        "reason": figures.reason,
        "ended_by": run.ended_by,
        "actions_scheduled": figures.actions_scheduled,
        "actions_succeeded": figures.actions_succeeded,
        "replans": figures.replans,
        "sim_s": _round(figures.sim_s),
        "wall_s": _round(figures.wall_s),
        "run_wall_s": _round(run.run_wall_s),
        "disturbances": [
            {key: _round(value) for key, value in asdict(d).items()} for d in figures.disturbances
        ],
        "perception_detections": len(errors),
        "perception_error_p95_mm": _round(p95),
        "recording": str(run.recording),
        "log": str(run.log),
    }


def _round(value: Any) -> Any:
    return round(value, 3) if isinstance(value, float) else value


__all__ = [
    "ConfigError",
    "ExperimentRun",
    "ScenarioRefused",
    "outcome_fields",
    "run_experiment",
    "stack_files",
]
