"""Running Fast Downward (the ``up-fast-downward`` wheel) on a compiled task, under caps.

The outcome comes from the driver's exit code alone (see ``driver/returncodes.py`` in
the wheel), never from timing, so the same task and search give the same result on
every run; the caps are the only clocks involved.

Process rules:

- Each run is a process group of its own: a leader (``fast_downward_leader.py``, a new
  session) runs the driver, which starts the translator and the search. Whatever ends
  the run ends the whole group, so no search outlives its run.
- Caps: ``time_limit_s`` CPU seconds (the driver's ``--overall-time-limit``, backed by
  ``RLIMIT_CPU`` on every process of the group) and ``memory_limit_mb`` of address space
  per process (``--overall-memory-limit``, backed by ``RLIMIT_AS``). A starved run is
  also stopped after :func:`wall_deadline_s` of wall-clock time (TIMEOUT).
- :meth:`FastDownward.stop` ends every running group and refuses later runs (ERROR):
  a service calls it when it stops. A parent killed with SIGKILL leaves nothing behind
  either: the leader asks for SIGTERM at its parent's death and kills its group then.
- Limits outside ``(0, MAX_TIME_LIMIT_S]`` s and ``[MIN_MEMORY_LIMIT_MB,
  MAX_MEMORY_LIMIT_MB]`` MiB (NaN and infinities included) raise :class:`LimitError`.

Default search: ``astar(hmax())``. A* with h^max finds cost-optimal plans on the small
fetch-and-carry tasks this project plans for and, unlike LM-cut, accepts the axioms
that Fast Downward derives from quantified goals and conditional effects (and the
domain's own derived predicates). Both are admissible for general action costs: with a
``(:metric minimize (total-cost))`` the plan minimises the summed costs, and ``cost``
is the cost the search reports (``; cost = N`` in the plan file); without a metric
every action costs 1.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from schemas.plans import PlanOutcome as PlanOutcome  # re-exported: the one outcome type
from services.pddl.compile import CompiledTask, GroundStep
from services.pddl.errors import PddlError, PlannerSetupError

DEFAULT_SEARCH = ("--search", "astar(hmax())")
DEFAULT_TIME_LIMIT_S = 60.0
DEFAULT_MEMORY_LIMIT_MB = 4096
MAX_TIME_LIMIT_S = 24 * 3600.0
MIN_MEMORY_LIMIT_MB = 256  # the driver and the translator are Python processes
MAX_MEMORY_LIMIT_MB = 1024 * 1024
WALL_FACTOR = 1.5
WALL_SLACK_S = 5.0  # with the default 30 s: 50 s, within the executor's 60 s wait
_LEADER = Path(__file__).with_name("fast_downward_leader.py")
_PLAN_FILE = "sas_plan"
_OUTPUT_FILE = "output.log"
_OUTPUT_TAIL_LINES = 30


class LimitError(PddlError):
    """A time or memory limit that is not a number in its allowed range."""


@dataclass(frozen=True, slots=True)
class PlanResult:
    """``steps`` and ``cost`` are set only when ``outcome`` is SOLVED; ``output_tail``
    holds the planner's last lines of output, for diagnosing any other outcome;
    ``reason`` says in words why there is no plan."""

    outcome: PlanOutcome
    steps: tuple[GroundStep, ...] = ()
    cost: int | None = None
    exit_code: int | None = None
    output_tail: str = ""
    reason: str = ""


def driver_path() -> Path:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        raise PlannerSetupError("the up-fast-downward package is not installed")
    path = Path(spec.origin).parent / "downward" / "fast-downward.py"
    if not path.is_file():
        raise PlannerSetupError(f"Fast Downward driver not found at {path}")
    return path


def outcome_of(exit_code: int) -> PlanOutcome:
    """The outcome for a driver exit code (``driver/returncodes.py``). A plan found
    before running out of time or memory (1-3) is still a plan; an incomplete or
    bounded search that found nothing (12, 13) proved nothing; input errors and crashes
    (30-37, signals, unknown codes) are ERROR."""
    match exit_code:
        case 0 | 1 | 2 | 3:
            return PlanOutcome.SOLVED
        case 10 | 11:
            return PlanOutcome.UNSOLVABLE
        case 12 | 13:
            return PlanOutcome.SEARCH_INCOMPLETE
        case 20 | 22:
            return PlanOutcome.OUT_OF_MEMORY
        case 21 | 23 | 24:
            return PlanOutcome.TIMEOUT
        case _:
            return PlanOutcome.ERROR


_REASONS = {
    10: "the translator proved the goal unreachable",
    11: "the search proved the goal unreachable",
    12: "the search is incomplete and found no plan (not proved unsolvable)",
    13: "no plan within the search's cost bound (not proved unsolvable)",
    20: "the translator ran out of memory",
    21: "the translator ran out of time",
    22: "the search ran out of memory",
    23: "the search ran out of time",
    24: "the search ran out of memory and time",
}


def check_limits(time_limit_s: float, memory_limit_mb: int) -> None:
    """Raise :class:`LimitError` naming the value and the allowed range."""
    if not (math.isfinite(time_limit_s) and 0 < time_limit_s <= MAX_TIME_LIMIT_S):
        raise LimitError(
            f"time limit {time_limit_s!r} s is out of range: allowed 0 < s <= {MAX_TIME_LIMIT_S:g}"
        )
    if not MIN_MEMORY_LIMIT_MB <= memory_limit_mb <= MAX_MEMORY_LIMIT_MB:
        raise LimitError(
            f"memory limit {memory_limit_mb!r} MiB is out of range: allowed "
            f"{MIN_MEMORY_LIMIT_MB} to {MAX_MEMORY_LIMIT_MB}"
        )


def wall_deadline_s(time_limit_s: float) -> float:
    """Wall-clock seconds after which a run is stopped whatever its CPU time."""
    return WALL_FACTOR * math.ceil(time_limit_s) + WALL_SLACK_S


class FastDownward:
    """Runs Fast Downward in capped process groups; :meth:`stop` ends them all.

    Thread-safe: runs may go on in several threads while another calls ``stop``."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._running: set[subprocess.Popen[bytes]] = set()
        self._stopped = False

    @property
    def running(self) -> tuple[int, ...]:
        """The process-group ids of the runs going on now."""
        with self._lock:
            return tuple(process.pid for process in self._running)

    def stop(self) -> None:
        """End every running group now; every later run returns ERROR at once."""
        with self._lock:
            self._stopped = True
            for process in self._running:
                _kill_group(process.pid)

    def run(
        self,
        task: CompiledTask,
        search: tuple[str, ...] = DEFAULT_SEARCH,
        time_limit_s: float = DEFAULT_TIME_LIMIT_S,
        memory_limit_mb: int = DEFAULT_MEMORY_LIMIT_MB,
    ) -> PlanResult:
        """Plan for ``task``. ``search`` is passed to the driver after the input files,
        e.g. ``("--search", "astar(lmcut())")`` or ``("--alias", "lama-first")`` (an
        alias goes before the files, which this method handles)."""
        check_limits(time_limit_s, memory_limit_mb)
        driver = driver_path()
        time_s = math.ceil(time_limit_s)
        with tempfile.TemporaryDirectory(prefix="refplan-fd-") as directory:
            workdir = Path(directory)
            (workdir / "domain.pddl").write_text(task.domain_text, encoding="utf-8")
            (workdir / "problem.pddl").write_text(task.problem_text, encoding="utf-8")
            before, after = (search, ()) if search[:1] == ("--alias",) else ((), search)
            command = [
                sys.executable, str(_LEADER),
                "--parent-pid", str(os.getpid()),
                # Above the driver's own limits, which it sets on each component.
                "--cpu-s", str(time_s + 2), "--memory-mb", str(memory_limit_mb),
                "--", str(driver),
                "--overall-time-limit", f"{time_s}s",
                "--overall-memory-limit", f"{memory_limit_mb}M",
                "--plan-file", _PLAN_FILE,
                *before, "domain.pddl", "problem.pddl", *after,
            ]  # fmt: skip
            with (workdir / _OUTPUT_FILE).open("wb") as output:
                exit_code = self._run_group(command, workdir, output, time_limit_s)
            tail = _tail((workdir / _OUTPUT_FILE).read_bytes())
            if self._stopped and (exit_code is None or exit_code < 0):
                return PlanResult(
                    PlanOutcome.ERROR, output_tail=tail, reason="stopped: the runner was stopped"
                )
            if exit_code is None:
                return PlanResult(
                    PlanOutcome.TIMEOUT,
                    output_tail=tail,
                    reason=f"stopped after {wall_deadline_s(time_limit_s):g} s of wall-clock "
                    f"time (the CPU limit is {time_s} s)",
                )
            return _result(exit_code, workdir / _PLAN_FILE, task, tail)

    def _run_group(
        self, command: list[str], workdir: Path, output: IO[bytes], time_limit_s: float
    ) -> int | None:
        """Run ``command`` as a new session; its exit code, or None at the wall deadline.
        The group is killed whatever the leader's end, before the leader is reaped (a
        reaped leader's pid, the group id, could be reused)."""
        with self._lock:
            if self._stopped:
                return -signal.SIGTERM
            process = subprocess.Popen(
                command,
                cwd=workdir,
                stdin=subprocess.DEVNULL,
                stdout=output,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
            self._running.add(process)
        exited = _wait_exited(process.pid, wall_deadline_s(time_limit_s))
        with self._lock:
            self._running.discard(process)
            _kill_group(process.pid)
        code = process.wait()
        return code if exited else None


_DEFAULT = FastDownward()


def run_fast_downward(
    task: CompiledTask,
    search: tuple[str, ...] = DEFAULT_SEARCH,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    memory_limit_mb: int = DEFAULT_MEMORY_LIMIT_MB,
) -> PlanResult:
    """:meth:`FastDownward.run` of a runner shared by the callers that never stop."""
    return _DEFAULT.run(task, search, time_limit_s, memory_limit_mb)


def _result(exit_code: int, plan_file: Path, task: CompiledTask, tail: str) -> PlanResult:
    outcome = outcome_of(exit_code)
    if outcome is PlanOutcome.SOLVED and plan_file.is_file():
        steps, cost = parse_plan(plan_file.read_text(encoding="utf-8"), task)
        return PlanResult(outcome, steps, cost, exit_code, tail)
    if outcome is PlanOutcome.SOLVED:
        outcome, reason = PlanOutcome.ERROR, "Fast Downward reported a plan but wrote none"
    elif exit_code < 0:
        reason = f"Fast Downward was ended by signal {signal.Signals(-exit_code).name}"
    else:
        reason = _REASONS.get(exit_code, f"Fast Downward failed with exit code {exit_code}")
    return PlanResult(outcome, exit_code=exit_code, output_tail=tail, reason=reason)


def _wait_exited(pid: int, timeout_s: float) -> bool:
    """Wait until ``pid`` exits, without reaping it; False if it still runs after
    ``timeout_s``."""
    descriptor = os.pidfd_open(pid)
    try:
        poller = select.poll()
        poller.register(descriptor, select.POLLIN)
        return bool(poller.poll(timeout_s * 1000))
    finally:
        os.close(descriptor)


def _kill_group(group: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(group, signal.SIGKILL)


def parse_plan(text: str, task: CompiledTask) -> tuple[tuple[GroundStep, ...], int]:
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


def _tail(output: bytes) -> str:
    text = output.decode("utf-8", "replace")
    return "\n".join(text.splitlines()[-_OUTPUT_TAIL_LINES:])
