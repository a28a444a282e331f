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


class StepFailure(enum.Enum):
    """Why a step failed: the robot said so, or the executor gave up on it."""

    SKILL_FAILED = "skill_failed"  # the robot ended the skill FAILED
    REFUSED = "refused"  # the robot did not accept the call
    DEADLINE = "deadline"  # the skill did not end by its deadline (sim time)
    ROBOT_RESTARTED = "robot_restarted"  # the robot went away and came back meanwhile


# `index` is the step's place in its plan; `number` counts the goal's steps across
# replans and executor restarts (1, 2, ...; 0 from executors older than the field).


class StepStarted(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str
    step: PlanStep
    number: int = 0
    deadline_ns: int = 0  # sim time by which the skill must end; 0: none


class StepSucceeded(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str
    number: int = 0


class StepFailed(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    plan_id: str
    index: int
    skill_id: str
    reason: str
    number: int = 0
    failure: StepFailure = StepFailure.SKILL_FAILED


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
    """One change of a goal's execution; `stamp_ns` is the executor's latest sim time
    (from `sim/clock` and the inputs it handled) when it decided the change."""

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
