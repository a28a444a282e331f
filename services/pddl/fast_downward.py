"""Running Fast Downward (the ``up-fast-downward`` wheel) on a compiled task.

The driver runs as a subprocess of the current interpreter in a fresh temporary
directory, so concurrent calls never share files. The outcome comes from the driver's
exit code alone (see ``driver/returncodes.py`` in the wheel), never from timing, so the
same task and search give the same result on every run; the time limit is the only
clock involved.

Default search: ``astar(hmax())``. A* with h^max finds cost-optimal plans on the small
fetch-and-carry tasks this project plans for and, unlike LM-cut, accepts the axioms
that Fast Downward derives from quantified goals and conditional effects.
"""

from __future__ import annotations

import enum
import importlib.util
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from services.pddl.compile import CompiledTask, PlanStep
from services.pddl.errors import PlannerSetupError

DEFAULT_SEARCH = ("--search", "astar(hmax())")
DEFAULT_TIME_LIMIT_S = 60.0
_PLAN_FILE = "sas_plan"
_OUTPUT_TAIL_LINES = 30


class PlanOutcome(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    OUT_OF_MEMORY = "out_of_memory"
    INVALID_INPUT = "invalid_input"
    ERROR = "error"


# Exit codes of the driver (driver/returncodes.py). A plan found before running out of
# time or memory (codes 1-3) is still a plan.
_OUTCOMES = {
    0: PlanOutcome.SOLVED,
    1: PlanOutcome.SOLVED,
    2: PlanOutcome.SOLVED,
    3: PlanOutcome.SOLVED,
    10: PlanOutcome.UNSOLVABLE,
    11: PlanOutcome.UNSOLVABLE,
    12: PlanOutcome.UNSOLVABLE,
    13: PlanOutcome.UNSOLVABLE,
    20: PlanOutcome.OUT_OF_MEMORY,
    21: PlanOutcome.TIMEOUT,
    22: PlanOutcome.OUT_OF_MEMORY,
    23: PlanOutcome.TIMEOUT,
    24: PlanOutcome.TIMEOUT,
    31: PlanOutcome.INVALID_INPUT,
    33: PlanOutcome.INVALID_INPUT,
    36: PlanOutcome.INVALID_INPUT,
}


@dataclass(frozen=True, slots=True)
class PlanResult:
    """``steps`` and ``cost`` are set only when ``outcome`` is SOLVED; ``output_tail``
    holds the planner's last lines of output, for diagnosing any other outcome."""

    outcome: PlanOutcome
    steps: tuple[PlanStep, ...] = ()
    cost: int | None = None
    exit_code: int | None = None
    output_tail: str = ""


def driver_path() -> Path:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        raise PlannerSetupError("the up-fast-downward package is not installed")
    path = Path(spec.origin).parent / "downward" / "fast-downward.py"
    if not path.is_file():
        raise PlannerSetupError(f"Fast Downward driver not found at {path}")
    return path


def outcome_of(exit_code: int) -> PlanOutcome:
    """The outcome for a driver exit code; unknown codes and crashes are ERROR."""
    return _OUTCOMES.get(exit_code, PlanOutcome.ERROR)


def run_fast_downward(
    task: CompiledTask,
    search: tuple[str, ...] = DEFAULT_SEARCH,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
) -> PlanResult:
    """Plan for ``task``. ``search`` is passed to the driver after the input files,
    e.g. ``("--search", "astar(lmcut())")`` or ``("--alias", "lama-first")`` (an alias
    goes before the files, which this function handles)."""
    driver = driver_path()
    with tempfile.TemporaryDirectory(prefix="refplan-fd-") as directory:
        workdir = Path(directory)
        (workdir / "domain.pddl").write_text(task.domain_text, encoding="utf-8")
        (workdir / "problem.pddl").write_text(task.problem_text, encoding="utf-8")
        before, after = (search, ()) if search[:1] == ("--alias",) else ((), search)
        command = [
            sys.executable,
            str(driver),
            "--overall-time-limit",
            f"{max(1, round(time_limit_s))}s",
            "--plan-file",
            _PLAN_FILE,
            *before,
            "domain.pddl",
            "problem.pddl",
            *after,
        ]
        try:
            completed = subprocess.run(
                command,
                cwd=workdir,
                capture_output=True,
                text=True,
                timeout=time_limit_s + 30,
                check=False,
            )
        except subprocess.TimeoutExpired as expired:
            return PlanResult(PlanOutcome.TIMEOUT, output_tail=_tail(expired.stdout))
        tail = _tail(completed.stdout + completed.stderr)
        outcome = outcome_of(completed.returncode)
        plan_file = workdir / _PLAN_FILE
        if outcome is not PlanOutcome.SOLVED or not plan_file.is_file():
            if outcome is PlanOutcome.SOLVED:
                outcome = PlanOutcome.ERROR
            return PlanResult(outcome, exit_code=completed.returncode, output_tail=tail)
        steps, cost = parse_plan(plan_file.read_text(encoding="utf-8"), task)
        return PlanResult(outcome, steps, cost, completed.returncode, tail)


def parse_plan(text: str, task: CompiledTask) -> tuple[tuple[PlanStep, ...], int]:
    """Steps of a plan file, and its cost (from the ``; cost = N`` line, or the number
    of steps if the line is missing)."""
    steps = []
    cost = None
    for line in text.splitlines():
        line = line.strip()
        if line.startswith(";"):
            words = line.lstrip("; ").split()
            if words[:2] == ["cost", "="]:
                cost = int(words[2])
        elif line:
            steps.append(task.decode(line))
    return tuple(steps), len(steps) if cost is None else cost


def _tail(output: str | bytes | None) -> str:
    if output is None:
        return ""
    if isinstance(output, bytes):
        output = output.decode("utf-8", "replace")
    return "\n".join(output.splitlines()[-_OUTPUT_TAIL_LINES:])
