"""A generated household task that keeps Fast Downward busy for minutes, and a look at
the processes of a Fast Downward process group.

Five vessels to carry to the bathroom shelf in a 20-object household (seed 0): the
translator needs a few seconds, then A* with h^max searches for minutes (measured: still
searching after 120 CPU seconds), so a test can stop it mid-search.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import psutil

from schemas.goals import PddlGoal
from services.bench.goals_child import HOUSEHOLD
from services.pddl import CompiledTask, Problem, compile_task, load_domain, parse_problem
from services.scenarios import household
from services.world.resolve import resolve_goal

OBJECTS, SEED, VESSELS = 20, 0, 5
DOMAIN = HOUSEHOLD / "domain.pddl"
SEARCH_BINARY = "downward"


def problem_text() -> str:
    return household.generate(OBJECTS, SEED).to_pddl()


def problem() -> Problem:
    return parse_problem(problem_text(), load_domain(DOMAIN), "<long search>")


def goal(world: Problem) -> PddlGoal:
    vessels = [o for o, kind in world.objects.items() if kind in ("cup", "glass")][:VESSELS]
    assert len(vessels) == VESSELS
    return PddlGoal(
        pddl="(and " + " ".join(f"(= (position {v}) bathroom-shelf)" for v in vessels) + ")"
    )


def task() -> CompiledTask:
    world = problem()
    resolved = resolve_goal(goal(world), world)
    return compile_task(
        world.domain,
        world,
        resolved.condition,
        resolved.extra_facts,
        resolved.extra_predicates,
    )


def write_problem(folder: Path) -> Path:
    path = folder / "long-search.pddl"
    path.write_text(problem_text(), encoding="utf-8")
    return path


def group_members(group: int) -> list[psutil.Process]:
    """The live (not zombie) processes of process group `group`."""
    members = []
    for process in psutil.process_iter():
        with contextlib.suppress(psutil.Error, ProcessLookupError):
            if os.getpgid(process.pid) == group and process.status() != psutil.STATUS_ZOMBIE:
                members.append(process)
    return members


def searching(group: int) -> bool:
    """Whether the search binary runs in `group` (the translator has finished)."""
    return any(_name(p) == SEARCH_BINARY for p in group_members(group))


def alive(processes: list[psutil.Process]) -> list[psutil.Process]:
    found = []
    for process in processes:
        with contextlib.suppress(psutil.Error):
            if process.is_running() and process.status() != psutil.STATUS_ZOMBIE:
                found.append(process)
    return found


def _name(process: psutil.Process) -> str:
    with contextlib.suppress(psutil.Error):
        return process.name()
    return ""
