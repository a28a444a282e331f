"""Plan requests and typed planning outcomes."""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Kind, Message, Topic
from schemas.goals import Goal
from schemas.world import Fact


class PlanOutcome(enum.Enum):
    """What planning a goal came to: the one outcome type of the planner, the library
    runner (`services.pddl.fast_downward`) and the wire."""

    SOLVED = "solved"
    GOAL_HOLDS = "goal_holds"  # nothing to do: the goal is already true
    UNSOLVABLE = "unsolvable"  # proved: no plan exists
    # No plan found, but not proved unsolvable: an incomplete search gave up, or no plan
    # exists within the search's cost bound (Fast Downward's exit codes 12 and 13).
    SEARCH_INCOMPLETE = "search_incomplete"
    TIMEOUT = "timeout"
    OUT_OF_MEMORY = "out_of_memory"
    INVALID_GOAL = "invalid_goal"
    ERROR = "error"


class PlanStep(msgspec.Struct, frozen=True, kw_only=True):
    action: str
    args: tuple[str, ...]
    adds: tuple[Fact, ...] = ()  # expected effects, ground
    deletes: tuple[Fact, ...] = ()


class PlanRequest(Message, frozen=True, kw_only=True):
    domain: str
    revision: int  # the KB revision to plan from
    goal: Goal
    goal_id: str = ""
    time_limit_s: float = 0.0  # 0: the planner's configured default


class PlanReply(Message, frozen=True, kw_only=True):
    outcome: PlanOutcome
    revision: int
    steps: tuple[PlanStep, ...] = ()
    cost: float = 0.0
    reason: str = ""
    plan_id: str = ""
    goal_id: str = ""
    cached: bool = False


PLANNER_PLAN: Topic[PlanRequest, PlanReply] = Topic(
    "planner/plan",
    PlanRequest,
    kind=Kind.QUERYABLE,
    reply=PlanReply,
    doc="plan request -> plan or typed outcome",
)
