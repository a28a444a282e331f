"""Child process: one domain/problem pair of `refplan bench corpus`.

``python -m services.bench.corpus_child --domain D --problem P ...`` prints one JSON
object (a row of :mod:`services.bench.corpus_bench`) and nothing else on stdout.

Stages, each under a budget of wall-clock seconds that the child enforces itself
(``SIGALRM``), so a stage that would run on is cut and named (``status`` ``over_budget``,
``stage`` parse or menus) instead of hanging the benchmark:

1. ``parse``: the domain and the problem (``ok``, or ``unsupported`` / ``error`` with
   the library's ``file:line:column:`` message);
2. ``menus``: the menus' reachability of the initial state and the root menu
   (``root_menu_s``), then ``--walks`` seeded random walks through the menus: a random
   action, then random entries (``refine``, ``other`` or ``any``; never ``back``) until
   the goal is complete, at most :data:`MAX_STEPS_PER_WALK` choices;
3. ``verdicts``: Fast Downward on each distinct goal reached (``solved``,
   ``unsolvable`` when it proved there is no plan, ``unknown`` for anything else
   within ``--fd-time-cap-s``), outside the alarm: the runner caps itself.

``--reachability relaxed`` uses the delete relaxation alone (the paper's menus), to
compare with the default ``mutex`` (:func:`services.goals.reachability.relaxed`).
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import FrameType

from schemas.plans import PlanOutcome
from services.goals import EntryKind, GoalMenu, IndexCache
from services.goals.goal import ActionGoal
from services.goals.reachability import Reachability, relaxed
from services.pddl import PddlError, Problem, UnsupportedFeatureError, load_domain, load_problem
from services.pddl.fast_downward import run_fast_downward
from services.pddl.reachability import relaxed_reachability

MAX_STEPS_PER_WALK = 100
FD_MEMORY_LIMIT_MB = 2048
_WALK_KINDS = (EntryKind.REFINE, EntryKind.OTHER, EntryKind.ANY)


class OverBudget(Exception):
    """A stage ran past its budget."""


@contextmanager
def budget(seconds: float) -> Iterator[None]:
    """Raise :class:`OverBudget` in this (main) thread after ``seconds``."""

    def expire(signum: int, frame: FrameType | None) -> None:
        raise OverBudget

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def verdict_of(outcome: PlanOutcome) -> str:
    match outcome:
        case PlanOutcome.SOLVED | PlanOutcome.GOAL_HOLDS:
            return "solved"
        case PlanOutcome.UNSOLVABLE:
            return "unsolvable"
    return "unknown"


def reachability_of(kind: str, problem: Problem) -> Reachability:
    if kind == "relaxed":
        return relaxed_reachability(problem, problem.init)
    return relaxed(problem, problem.init)


def walk_goals(
    problem: Problem, reach: Reachability, walks: int, rng: random.Random
) -> tuple[float, int, list[tuple[str, str, ActionGoal]]]:
    """Root menu seconds, actions offered, and the distinct goals the walks reached
    (as ``(pddl, action instance text, goal)``)."""
    started = time.perf_counter()
    indexes = IndexCache(problem, None)
    root = GoalMenu(problem, reachability=reach, indexes=indexes)
    actions = [e.label for e in root.menu.entries if e.kind is EntryKind.ACTION]
    root_menu_s = time.perf_counter() - started
    goals: dict[str, tuple[str, str, ActionGoal]] = {}
    for _ in range(walks if actions else 0):
        walk = GoalMenu(problem, reachability=reach, indexes=indexes)
        walk.choose(rng.choice(actions))
        for _ in range(MAX_STEPS_PER_WALK):
            if walk.is_complete:
                break
            entries = [e for e in walk.menu.entries if e.kind in _WALK_KINDS]
            if not entries:
                break
            walk.choose(rng.choice(entries))
        if walk.is_complete:
            goal = walk.goal()
            key = goal.pddl + repr(goal.compiled.facts)
            text = f"{goal.action} " + " ".join(
                ",".join(a.objects) if len(a.objects) <= 3 else f"{len(a.objects)} objects"
                for a in goal.arguments
            )
            goals.setdefault(key, (goal.pddl, text, goal))
    return root_menu_s, len(actions), list(goals.values())


def measure(
    domain_path: str,
    problem_path: str,
    *,
    seed: int,
    walks: int,
    fd_time_cap_s: float,
    parse_budget_s: float,
    menus_budget_s: float,
    reachability: str,
    name: str | None = None,
) -> dict[str, object]:
    """The child's row; walks are seeded by ``seed`` and the pair's ``name`` (its path
    within the corpus, so the same pair walks the same way wherever the corpus lies)."""
    row: dict[str, object] = {"status": "ok", "stage": None, "error": None}
    try:
        with budget(parse_budget_s):
            domain = load_domain(domain_path)
            problem = load_problem(problem_path, domain)
    except OverBudget:
        return {**row, "status": "over_budget", "stage": "parse"}
    except UnsupportedFeatureError as error:
        return {**row, "status": "unsupported", "stage": "parse", "error": str(error)}
    except (PddlError, OSError, UnicodeDecodeError, RecursionError) as error:
        return {**row, "status": "error", "stage": "parse", "error": str(error)}
    rng = random.Random(f"{seed}:{problem_path if name is None else name}")
    try:
        with budget(menus_budget_s):
            started = time.perf_counter()
            reach = reachability_of(reachability, problem)
            reachability_s = time.perf_counter() - started
            root_menu_s, actions, goals = walk_goals(problem, reach, walks, rng)
    except OverBudget:
        return {**row, "status": "over_budget", "stage": "menus"}
    except Exception as error:  # foreign material may hit any defect: report it, go on
        return {**row, "status": "error", "stage": "menus", "error": _described(error)}
    verdicts = []
    for pddl, text, goal in goals:
        started = time.perf_counter()
        try:
            result = run_fast_downward(
                goal.task(problem),
                time_limit_s=fd_time_cap_s,
                memory_limit_mb=FD_MEMORY_LIMIT_MB,
            )
            verdict, outcome = verdict_of(result.outcome), result.outcome.value
        except Exception as error:  # a goal the compiler or runner refuses: no verdict
            verdict, outcome = "unknown", f"error: {_described(error)}"
        verdicts.append(
            {
                "goal": text,
                "pddl": pddl,
                "verdict": verdict,
                "outcome": outcome,
                "fd_s": round(time.perf_counter() - started, 3),
            }
        )
    return {
        **row,
        "reachability_s": reachability_s,
        "root_menu_s": reachability_s + root_menu_s,
        "actions": actions,
        "goals": verdicts,
    }


def _described(error: BaseException) -> str:
    return f"{type(error).__name__}: {error}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m services.bench.corpus_child")
    parser.add_argument("--domain", required=True)
    parser.add_argument("--problem", required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--walks", type=int, required=True)
    parser.add_argument("--fd-time-cap-s", type=float, required=True)
    parser.add_argument("--parse-budget-s", type=float, required=True)
    parser.add_argument("--menus-budget-s", type=float, required=True)
    parser.add_argument("--reachability", choices=("mutex", "relaxed"), required=True)
    parser.add_argument("--name", default=None, help="the pair's path within the corpus")
    args = parser.parse_args(argv)
    row = measure(
        args.domain,
        args.problem,
        seed=args.seed,
        walks=args.walks,
        fd_time_cap_s=args.fd_time_cap_s,
        parse_budget_s=args.parse_budget_s,
        menus_budget_s=args.menus_budget_s,
        reachability=args.reachability,
        name=args.name,
    )
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
