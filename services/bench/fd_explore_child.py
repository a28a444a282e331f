"""Child process: Fast Downward's translator exploration of one task, under caps.

``python -m services.bench.fd_explore_child DOMAIN PROBLEM --memory-cap-mb N
--cpu-cap-s S`` parses and normalizes the task with ``fast_downward.translate``, then
times ``instantiate.explore`` (the full delete-relaxation grounding: reachable atoms and
ground actions), in wall-clock and in CPU seconds. It prints one JSON object on stdout
and exits

* 0 with ``{"explore_s", "explore_cpu_s", "parse_s", "ground_actions",
  "reachable_atoms"}``;
* 3 with ``{"over_cap": "memory"}`` if the address-space cap (``RLIMIT_AS``) was hit;
* killed by ``SIGXCPU`` (or ``SIGKILL`` 5 s later) when it used up the CPU-time cap
  (``RLIMIT_CPU``): a CPU cap does not depend on what else the machine runs. A child
  whose address space reached the memory cap by then was stuck at that cap (allocations
  failing and retried rather than raising), so it reports the memory cap instead.

The translator's own progress output goes to stderr, so stdout holds only the result.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import resource
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path

EXIT_OVER_MEMORY = 3
_CPU_GRACE_S = 5
# Memory held back while exploring and released on MemoryError, so reporting the
# failure does not itself fail for want of memory.
_RESERVE_BYTES = 8 * 1024 * 1024
_AT_CAP = 0.95  # of the memory cap: "reached it"


def _cap(memory_cap_mb: int, cpu_cap_s: float) -> None:
    limit = memory_cap_mb * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    seconds = max(1, math.ceil(cpu_cap_s))
    resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + _CPU_GRACE_S))

    def on_cpu_cap(signum: int, _frame: object) -> None:
        if _peak_address_space() >= _AT_CAP * limit:
            _report_memory_cap()
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)

    signal.signal(signal.SIGXCPU, on_cpu_cap)


def _peak_address_space() -> int:
    """The process's peak virtual size (what RLIMIT_AS limits), 0 if unknown."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmPeak:"):
                return int(line.split()[1]) * 1024
    return 0


def _report_memory_cap() -> None:
    os.write(1, json.dumps({"over_cap": "memory"}).encode() + b"\n")
    # Skip interpreter clean-up: freeing a huge, half-built model can take longer
    # than building it.
    os._exit(EXIT_OVER_MEMORY)


def explore(domain_path: str, problem_path: str) -> dict[str, float | int]:
    """Parse, normalize and explore the task; the timed figures of the module docstring."""
    from fast_downward.translate import (  # type: ignore[import-untyped]
        instantiate,
        normalize,
        options,
        pddl_parser,
    )

    options.set_options([domain_path, problem_path])
    started = time.perf_counter()
    task = pddl_parser.open(domain_filename=domain_path, problem_filename=problem_path)
    normalize.normalize(task)
    parsed, parsed_cpu = time.perf_counter(), time.process_time()
    _reachable, atoms, actions, _goals, _axioms, _params = instantiate.explore(task)
    explored, explored_cpu = time.perf_counter(), time.process_time()
    return {
        "parse_s": parsed - started,
        "explore_s": explored - parsed,
        "explore_cpu_s": explored_cpu - parsed_cpu,
        "ground_actions": len(actions),
        "reachable_atoms": len(atoms),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m services.bench.fd_explore_child")
    parser.add_argument("domain")
    parser.add_argument("problem")
    parser.add_argument("--memory-cap-mb", type=int, required=True)
    parser.add_argument("--cpu-cap-s", type=float, required=True)
    args = parser.parse_args(argv)
    _cap(args.memory_cap_mb, args.cpu_cap_s)
    reserve = bytearray(_RESERVE_BYTES)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            result = explore(args.domain, args.problem)
    except MemoryError:
        del reserve
        _report_memory_cap()
    del reserve
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
