"""What decision replay feeds the goals service, and how it builds one in-process
(the convention is in `services.replay.registry`).

Replayed, the service takes the recorded menu requests, the rebuilt kb's states, the owner
tokens where it saw them, and the rebuilt planner's verdicts where it took them
(`inputs/goals`), so it decides again which goals are impossible and which submissions it
refuses. It checks goals with its default search budget.

The goals it lets through are not handed to the rebuilt executor again: the executor takes
them from the recording, where it took them. (The goals service's handler waits for the
executor's answer, and its own exchange is recorded only after it: fed there, the executor
would take the goal, and the plan, later than it did.) A submission the recorded executor
refused is therefore replayed as let through by the goals service; the executor's refusal
is re-decided and compared on its own exchange.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from typing import Any

from schemas.base import Topic
from schemas.goals import GOALS_MENU, GOALS_SESSION, GOALS_SESSION_OWNER
from schemas.plans import PLANNER_PLAN
from schemas.taken import TAKEN_INPUTS
from schemas.world import KB_QUERY, KB_STATE
from services.goals.service import GoalsService
from services.goals.sessions import SessionTable
from services.goals.vocabulary import Vocabulary
from services.pddl import parse_domain, parse_problem
from services.runtime.bus import Bus

SERVICE = "goals"
CONSUMES: tuple[Topic[Any, Any], ...] = (GOALS_SESSION, KB_STATE, GOALS_SESSION_OWNER)
PRODUCES: tuple[Topic[Any, Any], ...] = (
    GOALS_MENU,
    TAKEN_INPUTS,
    PLANNER_PLAN,
    KB_QUERY,
)
REPORTS: tuple[Topic[Any, Any], ...] = (PLANNER_PLAN,)
NEEDS = ("domain", "problem")
AFTER = ("kb", "planner", "executor")


def build(bus: Bus, files: Mapping[str, str]) -> None:
    """A goals service of the run's problem and vocabulary (if the run recorded one) that,
    as its process does at start, first takes the kb's state."""
    _started(bus, files)


def rebuild(bus: Bus, files: Mapping[str, str], resumed: object) -> None:
    """The goals process that started after another in the run: its sessions are gone
    (nothing is resumed: `resumed` is None), as they were for the recorded one."""
    _started(bus, files)


def _started(bus: Bus, files: Mapping[str, str]) -> None:
    domain = parse_domain(files["domain"], "<recorded domain>")
    problem = parse_problem(files["problem"], domain, "<recorded problem>")
    vocabulary = None
    if "vocabulary" in files:
        data = tomllib.loads(files["vocabulary"])
        vocabulary = Vocabulary.from_mapping(data, "<recorded vocabulary>", domain)
    service = GoalsService(bus, SessionTable(problem, vocabulary), hand_over=False)
    service.start()
    service.catch_up()
