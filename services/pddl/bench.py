"""A micro-benchmark of relaxed reachability (the benchmark command lives elsewhere)."""

from __future__ import annotations

import resource
import time

from services.pddl.model import Problem
from services.pddl.reachability import relaxed_reachability


def measure_reachability(problem: Problem) -> dict[str, float | int]:
    """Seconds to explore ``problem`` and to answer one ``candidates`` query per action
    parameter with nothing chosen, the number of reachable atoms (intermediate
    relations included), and the process's peak resident memory so far in MiB."""
    start = time.perf_counter()
    reach = relaxed_reachability(problem)
    explored = time.perf_counter()
    for name, action in problem.domain.actions.items():
        free = [None] * len(action.params)
        for index in range(len(action.params)):
            reach.candidates(name, index, free)
    queried = time.perf_counter()
    return {
        "explore_s": explored - start,
        "candidates_s": queried - explored,
        "atoms": reach.fact_count(),
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
