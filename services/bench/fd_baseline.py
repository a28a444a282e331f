"""The classic baseline: Fast Downward grounds the whole task before anything else.

:func:`explore_in_child` runs :mod:`services.bench.fd_explore_child` in a fresh Python
process under a time cap and an address-space cap (the child sets ``RLIMIT_CPU`` and
``RLIMIT_AS`` on itself before importing the translator), so the baseline can neither
hang the benchmark nor exhaust the machine.

The time cap counts the child's CPU seconds, so whether a size is over the cap does not
depend on what else the machine runs; a starved child is still stopped after
:data:`WALL_FACTOR` times the cap of wall-clock time (then ``cap`` is ``wall``).

Outcome rule: ``ok`` if the child printed its figures; ``over_cap`` (with ``cap`` naming
``time``, ``wall`` or ``memory``) if it ran out of one. Any other failure of the child is
a :class:`BenchError` quoting its exit code and the tail of its stderr.
"""

from __future__ import annotations

import enum
import json
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from services.bench.errors import BenchError
from services.bench.fd_explore_child import EXIT_OVER_MEMORY
from services.bench.heartbeat import Progress, run_child

DEFAULT_TIME_CAP_S = 120.0
DEFAULT_MEMORY_CAP_MB = 8192
WALL_FACTOR = 3.0
_CPU_SIGNALS = (-signal.SIGXCPU, -signal.SIGKILL)


class FdExploreStatus(enum.StrEnum):
    OK = "ok"
    OVER_CAP = "over_cap"


@dataclass(frozen=True, slots=True)
class FdExploreResult:
    """Figures of one exploration; the counts and times are None unless ``status`` is ok."""

    status: FdExploreStatus
    cap: str | None = None
    explore_s: float | None = None
    explore_cpu_s: float | None = None
    parse_s: float | None = None
    ground_actions: int | None = None
    reachable_atoms: int | None = None


def explore_in_child(
    domain: Path,
    problem: Path,
    time_cap_s: float = DEFAULT_TIME_CAP_S,
    memory_cap_mb: int = DEFAULT_MEMORY_CAP_MB,
    progress: Progress = lambda _line: None,
    what: str = "Fast Downward grounding",
) -> FdExploreResult:
    """Explore the FD-ready task ``domain``/``problem`` in a capped child process;
    ``time_cap_s`` is in CPU seconds (see the module docstring). While it runs,
    ``progress`` hears ``"<what>: <n> s elapsed"`` every few seconds."""
    command = [
        sys.executable, "-m", "services.bench.fd_explore_child",
        str(domain), str(problem),
        "--memory-cap-mb", str(memory_cap_mb), "--cpu-cap-s", str(time_cap_s),
    ]  # fmt: skip
    try:
        done = run_child(command, what, progress, timeout_s=WALL_FACTOR * time_cap_s)
    except subprocess.TimeoutExpired:
        return FdExploreResult(FdExploreStatus.OVER_CAP, cap="wall")
    if done.returncode == EXIT_OVER_MEMORY:
        return FdExploreResult(FdExploreStatus.OVER_CAP, cap="memory")
    if done.returncode in _CPU_SIGNALS:
        return FdExploreResult(FdExploreStatus.OVER_CAP, cap="time")
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-5:]
        # Allocation failures outside Python's reach (C code under RLIMIT_AS) abort the
        # child instead of raising MemoryError.
        if any("MemoryError" in line or "std::bad_alloc" in line for line in tail):
            return FdExploreResult(FdExploreStatus.OVER_CAP, cap="memory")
        raise BenchError(
            f"Fast Downward exploration of {problem} failed with exit code "
            f"{done.returncode}: {' | '.join(tail)}"
        )
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    return FdExploreResult(FdExploreStatus.OK, **figures)
