"""What decision replay feeds the executor, and how it builds one in-process
(the convention is in `services.replay.registry`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import msgspec

from schemas.base import Topic
from schemas.clock import CLOCK
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL
from schemas.health import HEALTH
from schemas.plans import PLANNER_PLAN
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS
from schemas.taken import TAKEN_INPUTS
from schemas.world import KB_DELTA, KB_QUERY
from services.executor.service import ActiveGoal, ExecutorService
from services.pddl import parse_domain, parse_problem
from services.runtime.bus import Bus

SERVICE = "executor"
CONSUMES: tuple[Topic[Any, Any], ...] = (
    EXECUTOR_GOAL,
    SIM_SKILL_EVENTS,
    CLOCK,
    KB_DELTA,
    HEALTH,  # the robot's token: its changes are placed by `inputs/executor`
)
PRODUCES: tuple[Topic[Any, Any], ...] = (
    EXECUTOR_EVENTS,
    TAKEN_INPUTS,
    PLANNER_PLAN,
    SIM_SKILL,
    SIM_SKILL_CANCEL,
    KB_QUERY,
)
REPORTS: tuple[Topic[Any, Any], ...] = (PLANNER_PLAN,)  # each plan reply on inputs/executor
NEEDS = ("domain", "problem")
AFTER = ("kb", "planner")


def build(bus: Bus, files: Mapping[str, str]) -> None:
    """An executor without a run folder that, as its process does at start, first takes the
    kb's state."""
    _started(bus, files)


def rebuild(bus: Bus, files: Mapping[str, str], resumed: object) -> None:
    """The executor process that started after another in the run, taking up `resumed`
    (its recorded `Started.resumed`: the active goal its predecessor left, or None)."""
    service = _started(bus, files)
    service.take_up(None if resumed is None else msgspec.convert(resumed, ActiveGoal))


def _started(bus: Bus, files: Mapping[str, str]) -> ExecutorService:
    domain = parse_domain(files["domain"], "<recorded domain>")
    service = ExecutorService(bus, parse_problem(files["problem"], domain, "<recorded problem>"))
    service.start()
    service.world.fetch()
    return service
