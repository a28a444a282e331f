"""What decision replay feeds the executor, and how it builds one in-process
(the convention is in `services.replay.registry`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from schemas.base import Topic
from schemas.clock import CLOCK
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL
from schemas.plans import PLANNER_PLAN
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS
from schemas.world import KB_DELTA, KB_QUERY
from services.executor.service import ExecutorService
from services.pddl import parse_domain, parse_problem
from services.runtime.bus import Bus

SERVICE = "executor"
CONSUMES: tuple[Topic[Any, Any], ...] = (EXECUTOR_GOAL, SIM_SKILL_EVENTS, CLOCK, KB_DELTA)
PRODUCES: tuple[Topic[Any, Any], ...] = (
    EXECUTOR_EVENTS,
    PLANNER_PLAN,
    SIM_SKILL,
    SIM_SKILL_CANCEL,
    KB_QUERY,
)
NEEDS = ("domain", "problem")
AFTER = ("kb", "planner")


def build(bus: Bus, files: Mapping[str, str]) -> None:
    """An executor without a run folder that, as its process does at start, first takes the
    kb's state."""
    domain = parse_domain(files["domain"], "<recorded domain>")
    service = ExecutorService(bus, parse_problem(files["problem"], domain, "<recorded problem>"))
    service.start()
    service.world.fetch()
