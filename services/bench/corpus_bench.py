"""`refplan bench corpus DIR`: goal menus on planning material nobody here wrote.

Pairs (the IPC layouts): under DIR, every ``.pddl`` file whose name does not contain
``domain`` is a problem, and its domain is, in this order, ``domain_<stem>.pddl`` or
``domain-<stem>.pddl`` beside it, ``<prefix>-domain.pddl`` (``p01-domain.pddl`` for
``p01-airport1-p1.pddl``), or ``domain.pddl`` in the same folder. A problem with none of
them is listed with status ``no_domain``.

Each pair runs in a child process (:mod:`services.bench.corpus_child`: parse, the root
menu, seeded random walks through the menus, Fast Downward's verdict on every goal they
reached), killed after ``pair_timeout_s`` of wall-clock time (status ``timeout``) should
its own stage budgets fail to stop it.

Totals: pairs, by status; goals and their verdicts; ``unsolvable_offered_rate``, the
share of goals the menus offered that Fast Downward proved unsolvable (None for no
goals); the root menu's median and largest seconds. Rows keep only the unsolvable
goals' texts (``unsolvable_goals``) beside the counts.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from services.bench.errors import BenchError
from services.bench.heartbeat import Progress, run_child
from services.bench.stats import percentile

DEFAULT_WALKS = 10
DEFAULT_FD_TIME_CAP_S = 10.0
DEFAULT_PARSE_BUDGET_S = 30.0
DEFAULT_MENUS_BUDGET_S = 60.0
PAIR_SLACK_S = 30.0
VERDICTS = ("solved", "unsolvable", "unknown")
STATUSES = ("ok", "unsupported", "error", "over_budget", "timeout", "no_domain")


@dataclass(frozen=True, slots=True)
class Pair:
    name: str  # the problem's path relative to DIR
    domain: Path | None
    problem: Path


def discover(root: Path) -> list[Pair]:
    """The domain/problem pairs under ``root`` (module docstring), sorted by path."""
    if not root.is_dir():
        raise BenchError(f"corpus folder {str(root)!r} does not exist or is not a folder")
    pairs = []
    for problem in sorted(root.rglob("*.pddl")):
        if "domain" in problem.name.lower() or not problem.is_file():
            continue
        stem = problem.stem
        candidates = [
            f"domain_{stem}.pddl",
            f"domain-{stem}.pddl",
            f"{stem.split('-')[0]}-domain.pddl",
            "domain.pddl",
        ]
        domain = next(
            (problem.with_name(c) for c in candidates if problem.with_name(c).is_file()), None
        )
        pairs.append(Pair(str(problem.relative_to(root)), domain, problem))
    return pairs


@dataclass(frozen=True, slots=True)
class Settings:
    seed: int = 0
    walks: int = DEFAULT_WALKS
    fd_time_cap_s: float = DEFAULT_FD_TIME_CAP_S
    parse_budget_s: float = DEFAULT_PARSE_BUDGET_S
    menus_budget_s: float = DEFAULT_MENUS_BUDGET_S
    reachability: str = "mutex"

    def pair_timeout_s(self, goals_bound: int) -> float:
        """Wall-clock bound of one child: its stage budgets, every goal's planner run
        (at most one per walk) at twice its cap, and some slack."""
        fd_s = goals_bound * (2 * self.fd_time_cap_s + 5)
        return self.parse_budget_s + self.menus_budget_s + fd_s + PAIR_SLACK_S


def measure_pair(pair: Pair, settings: Settings, progress: Progress) -> dict[str, object]:
    """One pair's row: the child's figures, or why there are none."""
    row: dict[str, object] = {"pair": pair.name}
    if pair.domain is None:
        return {**row, "status": "no_domain", "stage": "parse", "error": "no domain file"}
    command = [
        sys.executable, "-m", "services.bench.corpus_child",
        "--domain", str(pair.domain), "--problem", str(pair.problem),
        "--seed", str(settings.seed), "--walks", str(settings.walks),
        "--fd-time-cap-s", str(settings.fd_time_cap_s),
        "--parse-budget-s", str(settings.parse_budget_s),
        "--menus-budget-s", str(settings.menus_budget_s),
        "--reachability", settings.reachability, "--name", pair.name,
    ]  # fmt: skip
    timeout_s = settings.pair_timeout_s(settings.walks)
    try:
        done = run_child(command, pair.name, progress, timeout_s=timeout_s, every_s=30.0)
    except subprocess.TimeoutExpired:
        return {**row, "status": "timeout", "stage": None, "error": f"over {timeout_s:g} s"}
    if done.returncode != 0 or not done.stdout.strip():
        tail = " | ".join(done.stderr.strip().splitlines()[-3:])
        return {**row, "status": "error", "stage": None, "error": f"exit {done.returncode}: {tail}"}
    child: dict[str, object] = json.loads(done.stdout)
    goals = child.pop("goals", [])
    assert isinstance(goals, list)
    counts = {v: sum(1 for g in goals if g["verdict"] == v) for v in VERDICTS}
    return {
        **row,
        **child,
        "goals": len(goals),
        **counts,
        "unsolvable_goals": [g["goal"] for g in goals if g["verdict"] == "unsolvable"],
    }


def totals(rows: list[dict[str, object]]) -> dict[str, object]:
    by_status = {s: sum(1 for r in rows if r["status"] == s) for s in STATUSES}
    goals = sum(int(r.get("goals", 0)) for r in rows)  # type: ignore[call-overload]
    verdicts = {v: sum(int(r.get(v, 0)) for r in rows) for v in VERDICTS}  # type: ignore[call-overload]
    roots = [float(r["root_menu_s"]) for r in rows if "root_menu_s" in r]  # type: ignore[arg-type]
    return {
        "pairs": len(rows),
        **by_status,
        "problems_with_goals": sum(1 for r in rows if r.get("goals")),
        "goals": goals,
        **verdicts,
        "unsolvable_offered_rate": verdicts["unsolvable"] / goals if goals else None,
        "root_menu_p50_s": percentile(roots, 50),
        "root_menu_max_s": max(roots, default=None),
    }


def run(root: Path, settings: Settings, progress: Progress) -> dict[str, object]:
    pairs = discover(root)
    if not pairs:
        raise BenchError(f"no problem files (*.pddl without 'domain' in the name) under {root}")
    rows = []
    for number, pair in enumerate(pairs, 1):
        row = measure_pair(pair, settings, progress)
        rows.append(row)
        summary = f"{row['status']}"
        if row["status"] == "ok":
            summary += (
                f", root menu {float(row['root_menu_s']):.2f} s, {row['goals']} goals, "  # type: ignore[arg-type]
                f"{row['unsolvable']} unsolvable, {row['unknown']} unknown"
            )
        elif row.get("error"):
            summary += f": {str(row['error'])[:160]}"
        progress(f"[{number}/{len(pairs)}] {pair.name}: {summary}")
    return {"totals": totals(rows), "settings": _settings(settings), "pairs": rows}


def _settings(settings: Settings) -> dict[str, object]:
    return {
        "seed": settings.seed,
        "walks": settings.walks,
        "fd_time_cap_s": settings.fd_time_cap_s,
        "parse_budget_s": settings.parse_budget_s,
        "menus_budget_s": settings.menus_budget_s,
        "reachability": settings.reachability,
    }
