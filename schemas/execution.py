"""Goal submission to the executor and the story of its execution."""

from __future__ import annotations

import enum

import msgspec

from schemas.base import Kind, Message, Topic
from schemas.goals import Goal
from schemas.plans import PlanOutcome, PlanStep


class SubmitGoal(Message, frozen=True, kw_only=True, tag=True):
    goal: Goal
    goal_id: str = ""


class CancelGoal(Message, frozen=True, kw_only=True, tag=True):
    goal_id: str


ExecutorRequest = SubmitGoal | CancelGoal


class GoalAccepted(Message, frozen=True, kw_only=True):
    goal_id: str


class ReplanReason(enum.Enum):
    PLAN_INVALID = "plan_invalid"  # an unexpected change broke the rest of the plan
    STEP_FAILED = "step_failed"
    PRECONDITION_FALSE = "precondition_false"


class PlanStarted(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    steps: tuple[PlanStep, ...]
    revision: int


class StepStarted(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str
    step: PlanStep


class StepSucceeded(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str


class StepFailed(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str
    reason: str


class Replanned(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    old_plan_id: str
    reason: ReplanReason
    detail: str
    revision: int


class GoalReached(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    revision: int
    by_world: bool = False  # the world made it true, not the plan


class GoalFailed(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    outcome: PlanOutcome
    reason: str


class GoalCancelled(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    pass


ExecutionChange = (
    PlanStarted
    | StepStarted
    | StepSucceeded
    | StepFailed
    | Replanned
    | GoalReached
    | GoalFailed
    | GoalCancelled
)


class ExecutionEvent(Message, frozen=True, kw_only=True):
    goal_id: str
    event: ExecutionChange
    run_id: str = ""


EXECUTOR_GOAL: Topic[ExecutorRequest, GoalAccepted] = Topic(
    "executor/goal",
    ExecutorRequest,
    kind=Kind.QUERYABLE,
    reply=GoalAccepted,
    doc="goal submission and cancel",
)
EXECUTOR_EVENTS: Topic[ExecutionEvent, None] = Topic(
    "executor/events", ExecutionEvent, doc="execution events"
)
