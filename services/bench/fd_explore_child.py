"""Child process: Fast Downward's translator exploration of one task, under a memory cap.

``python -m services.bench.fd_explore_child DOMAIN PROBLEM --memory-cap-mb N`` parses and
normalizes the task with ``fast_downward.translate``, then times
``instantiate.explore`` (the full delete-relaxation grounding: reachable atoms and ground
actions). It prints one JSON object on stdout and exits

* 0 with ``{"explore_s", "parse_s", "ground_actions", "reachable_atoms"}``;
* 3 with ``{"over_cap": "memory"}`` if the address-space cap (``RLIMIT_AS``) was hit.

The translator's own progress output goes to stderr, so stdout holds only the result.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import resource
import sys
import time
from collections.abc import Sequence

EXIT_OVER_MEMORY = 3
# Memory held back while exploring and released on MemoryError, so reporting the
# failure does not itself fail for want of memory.
_RESERVE_BYTES = 8 * 1024 * 1024


def _cap_memory(memory_cap_mb: int) -> None:
    limit = memory_cap_mb * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def explore(domain_path: str, problem_path: str) -> dict[str, float | int]:
    """Parse, normalize and explore the task; the timed figures of the module docstring."""
    from fast_downward.translate import instantiate, normalize, options, pddl_parser

    options.set_options([domain_path, problem_path])
    started = time.perf_counter()
    task = pddl_parser.open(domain_filename=domain_path, problem_filename=problem_path)
    normalize.normalize(task)
    parsed = time.perf_counter()
    _reachable, atoms, actions, _goals, _axioms, _params = instantiate.explore(task)
    explored = time.perf_counter()
    return {
        "parse_s": parsed - started,
        "explore_s": explored - parsed,
        "ground_actions": len(actions),
        "reachable_atoms": len(atoms),
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m services.bench.fd_explore_child")
    parser.add_argument("domain")
    parser.add_argument("problem")
    parser.add_argument("--memory-cap-mb", type=int, required=True)
    args = parser.parse_args(argv)
    _cap_memory(args.memory_cap_mb)
    reserve = bytearray(_RESERVE_BYTES)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            result = explore(args.domain, args.problem)
    except MemoryError:
        del reserve
        os.write(1, json.dumps({"over_cap": "memory"}).encode() + b"\n")
        # Skip interpreter clean-up: freeing a huge, half-built model can take longer
        # than building it.
        os._exit(EXIT_OVER_MEMORY)
    del reserve
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
