"""The closed-loop stack for tests: the shipped stack file with a test's own disturbance
script and a faster clock, plus a client that submits goals and collects events."""

from __future__ import annotations

import threading
import tomllib
from pathlib import Path
from typing import Any

from schemas.execution import (
    EXECUTOR_EVENTS,
    EXECUTOR_GOAL,
    ExecutionEvent,
    GoalCancelled,
    GoalFailed,
    GoalReached,
    SubmitGoal,
)
from schemas.goals import Goal
from services.runtime.bus import Bus
from services.runtime.config import toml_value

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "deploy" / "stacks" / "closed-loop.toml"


def _stack_path(path: Path) -> str:
    """`path` as a stack file names it: through `{root}` when inside the checkout, so a
    recording of the run (its stack is one of its inputs) names no path of this machine."""
    try:
        return "{root}/" + path.resolve().relative_to(REPO).as_posix()
    except ValueError:
        return str(path)


def closed_loop_stack(tmp_path: Path, disturbances: str = "", step_period_s: float = 0.01) -> Path:
    """A copy of the shipped closed-loop stack whose skill server uses `disturbances`
    (TOML text, possibly empty) and advances one step every `step_period_s`."""
    stack = tomllib.loads(SHIPPED.read_text())
    script = tmp_path / "disturbances.toml"
    script.write_text(disturbances)
    lines = [f"name = {toml_value(stack['name'])}"]
    for service in stack["services"]:
        command = list(service["command"])
        if service["name"] == "skills":
            at = command.index("--disturbances")
            command[at + 1] = _stack_path(script)
            command += ["--step-period-s", str(step_period_s)]
        lines.append("\n[[services]]")
        lines += [
            f"{key} = {toml_value(value)}" for key, value in {**service, "command": command}.items()
        ]
    path = tmp_path / "closed-loop.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


class GoalWatcher:
    """Collects the execution events of every goal seen on the bus."""

    def __init__(self, bus: Bus) -> None:
        self.bus = bus
        self.events: list[ExecutionEvent] = []
        self._lock = threading.Lock()
        bus.subscribe(EXECUTOR_EVENTS, self._on_event)

    def _on_event(self, event: ExecutionEvent, _key: str) -> None:
        with self._lock:
            self.events.append(event)

    def submit(self, goal_id: str, goal: Goal) -> None:
        self.bus.request(EXECUTOR_GOAL, SubmitGoal(goal_id=goal_id, goal=goal), timeout_s=10)

    def of(self, goal_id: str) -> list[Any]:
        with self._lock:
            return [e.event for e in self.events if e.goal_id == goal_id]

    def kinds(self, goal_id: str) -> list[str]:
        return [type(e).__name__ for e in self.of(goal_id)]

    def ended(self, goal_id: str) -> Any:
        return next(
            (
                e
                for e in self.of(goal_id)
                if isinstance(e, GoalReached | GoalFailed | GoalCancelled)
            ),
            None,
        )
