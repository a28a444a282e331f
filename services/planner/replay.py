"""What decision replay feeds the planner, and how it builds one in-process
(the convention is in `services.replay.registry`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from schemas.base import Topic
from schemas.plans import PLANNER_PLAN
from schemas.world import KB_QUERY, KB_STATE
from services.pddl import parse_domain, parse_problem
from services.planner.planning import Planner
from services.planner.service import PlannerService
from services.runtime.bus import Bus

SERVICE = "planner"
CONSUMES: tuple[Topic[Any, Any], ...] = (PLANNER_PLAN, KB_STATE)
PRODUCES: tuple[Topic[Any, Any], ...] = (KB_QUERY,)
NEEDS = ("domain", "problem")
AFTER = ("kb",)


def build(bus: Bus, files: Mapping[str, str]) -> None:
    """A planner of the run's problem with the default search; Fast Downward runs again."""
    domain = parse_domain(files["domain"], "<recorded domain>")
    PlannerService(
        bus, Planner(parse_problem(files["problem"], domain, "<recorded problem>"))
    ).start()
