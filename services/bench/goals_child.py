"""Child process: goal-menu timings for one generated household world.

``python -m services.bench.goals_child --objects N --seed S --walks K`` prints one JSON
object with the figures below and nothing else on stdout. It runs in its own process so
``peak_rss_mb`` (the process's maximum resident set, ``ru_maxrss``) belongs to this size.

What is timed (wall clock, ``time.perf_counter``; the two totals also in CPU seconds of
this process, ``reachability_cpu_s`` and ``root_menu_cpu_s``, which do not grow when
other work shares the machine)
    ``reachability_s``  the menus' reachability of the initial state: lifted relaxed
                        reachability after the mutex pruning
                        (``services.goals.reachability.relaxed``).
    ``root_menu_s``     building the session and its root (action) menu, plus, as in the
                        paper's "initial partitions are chosen for all actions", choosing
                        each offered action once to build its first argument menu (then
                        ``back``). The reachability computed above is reused, not redone.
    ``refine_s``        one sample per refinement: choosing an entry and building the
                        menu that follows. Walks are seeded random: a random action, then
                        random refining entries (``other`` included, ``any``/``back``
                        never) until the goal is complete.
"""

from __future__ import annotations

import argparse
import json
import random
import resource
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from services.goals import Entry, EntryKind, GoalMenu, IndexCache, Vocabulary
from services.goals.reachability import relaxed
from services.pddl import Problem, load_domain, parse_problem
from services.scenarios import household

HOUSEHOLD = Path(__file__).resolve().parents[2] / "domains" / "household"
MAX_STEPS_PER_WALK = 200
_REFINING = (EntryKind.REFINE, EntryKind.OTHER)


def load_household(objects: int, seed: int) -> tuple[Problem, Vocabulary]:
    """The generated household problem and the household vocabulary."""
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    world = household.generate(objects, seed)
    problem = parse_problem(world.to_pddl(), domain, f"<{world.name}>")
    return problem, Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)


def _timed_menu(menu: GoalMenu, choice: Entry) -> float:
    started = time.perf_counter()
    menu.choose(choice)
    menu.menu  # noqa: B018 - building the next menu is part of the refinement
    return time.perf_counter() - started


def measure(objects: int, seed: int, walks: int) -> dict[str, object]:
    """The figures of the module docstring for one world."""
    problem, vocabulary = load_household(objects, seed)

    started, started_cpu = time.perf_counter(), time.process_time()
    reach = relaxed(problem, problem.init)  # the menus' reachability, mutexes included
    reachability_s = time.perf_counter() - started
    reachability_cpu_s = time.process_time() - started_cpu

    started, started_cpu = time.perf_counter(), time.process_time()
    indexes = IndexCache(problem, vocabulary)  # the walks share the world's indexes
    session = GoalMenu(problem, vocabulary=vocabulary, reachability=reach, indexes=indexes)
    actions = [e.label for e in session.menu.entries if e.kind is EntryKind.ACTION]
    for action in actions:
        session.choose(action)
        session.menu  # noqa: B018 - the first argument menu is part of the root menu
        session.back()
    root_menu_s = time.perf_counter() - started
    root_menu_cpu_s = time.process_time() - started_cpu

    rng = random.Random(seed)
    refine_s: list[float] = []
    for _ in range(walks):
        walk = GoalMenu(problem, vocabulary=vocabulary, reachability=reach, indexes=indexes)
        walk.choose(rng.choice(actions))
        for _ in range(MAX_STEPS_PER_WALK):
            if walk.is_complete:
                break
            entries = [e for e in walk.menu.entries if e.kind in _REFINING]
            refine_s.append(_timed_menu(walk, rng.choice(entries)))
    return {
        "objects": objects,
        "reachability_s": reachability_s,
        "reachability_cpu_s": reachability_cpu_s,
        "root_menu_s": root_menu_s,
        "root_menu_cpu_s": root_menu_cpu_s,
        "refine_s": refine_s,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m services.bench.goals_child")
    parser.add_argument("--objects", type=int, required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--walks", type=int, required=True)
    args = parser.parse_args(argv)
    print(json.dumps(measure(args.objects, args.seed, args.walks)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
