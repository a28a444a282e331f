"""A micro-benchmark of relaxed reachability (the benchmark command lives elsewhere)."""

from __future__ import annotations

import random
import resource
import time
from collections.abc import Callable, Set
from typing import ParamSpec

import numpy as np

from services.pddl.model import Problem
from services.pddl.reachability import relaxed_reachability

MENU_SET_SIZE = 3
"""How many objects a fixed earlier argument of a menu query allows."""

_Arguments = ParamSpec("_Arguments")


def measure_reachability(problem: Problem, seed: int = 0) -> dict[str, float | int]:
    """Time exploring ``problem`` and the queries of goal menus.

    ``candidates_s``: one ``candidates`` query per action parameter with nothing chosen.
    ``query_p95_ms`` / ``query_max_ms``: over the menu queries, ``candidates`` and
    ``has_instance`` for each parameter with 0, 1 or 2 of the parameters just before it
    fixed to ``MENU_SET_SIZE`` of their candidates (drawn with ``seed``). ``count_s``:
    ``instance_count`` of every action with nothing chosen. ``atoms`` counts reachable
    facts; ``stored_tuples`` and ``stored_boxes`` the tuples and cross products of all
    stored relations, intermediate ones included. ``peak_rss_mib`` is the process's
    peak resident memory so far.
    """
    start = time.perf_counter()
    reach = relaxed_reachability(problem)
    explored = time.perf_counter()
    free_candidates: dict[tuple[str, int], frozenset[str]] = {}
    for name, action in problem.domain.actions.items():
        free: list[Set[str] | None] = [None] * len(action.params)
        for index in range(len(action.params)):
            free_candidates[name, index] = reach.candidates(name, index, free)
    queried = time.perf_counter()
    for name, action in problem.domain.actions.items():
        reach.instance_count(name, [None] * len(action.params))
    counted = time.perf_counter()

    rng = random.Random(seed)
    query_s: list[float] = []
    for name, action in problem.domain.actions.items():
        for index in range(len(action.params)):
            for fixed in range(min(2, index) + 1):
                chosen: list[Set[str] | None] = [None] * len(action.params)
                for earlier in range(index - fixed, index):
                    pool = sorted(free_candidates[name, earlier])
                    chosen[earlier] = frozenset(rng.sample(pool, min(MENU_SET_SIZE, len(pool))))
                query_s.append(_seconds(reach.candidates, name, index, chosen))
                query_s.append(_seconds(reach.has_instance, name, chosen))
    size = reach.store_size()
    return {
        "explore_s": explored - start,
        "candidates_s": queried - explored,
        "count_s": counted - queried,
        "query_p95_ms": float(np.percentile(query_s, 95)) * 1000,
        "query_max_ms": max(query_s) * 1000,
        "atoms": reach.fact_count(),
        "stored_tuples": size.tuples,
        "stored_boxes": size.boxes,
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def _seconds(
    query: Callable[_Arguments, object], *args: _Arguments.args, **kwargs: _Arguments.kwargs
) -> float:
    start = time.perf_counter()
    query(*args, **kwargs)
    return time.perf_counter() - start
