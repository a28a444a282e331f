"""Skill calls to the robot and their feedback."""

from __future__ import annotations

import enum

from schemas.base import Kind, Message, Topic


class SkillCall(Message, frozen=True, kw_only=True):
    """Run a skill. The robot owns the clock; `stamp_ns` is the caller's latest sim time.

    The skill contract: a skill ends (SUCCEEDED or FAILED, with a reason) by
    `deadline_ns` of sim time, or the caller gives up on it; a skill's effects reach the
    kb before its SUCCEEDED event, and if the robot cannot deliver them by the deadline
    the skill FAILS saying so. A restarted robot knows no skill of its predecessor."""

    skill_id: str
    action: str  # the PDDL action the skill implements: approach, grasp, drop, ...
    args: tuple[str, ...]
    plan_id: str = ""
    goal_id: str = ""
    deadline_ns: int = 0  # sim time by which the skill must have ended; 0: no deadline


class SkillAccepted(Message, frozen=True, kw_only=True):
    skill_id: str
    step: int  # sim step at which the call will be applied


class SkillStatus(enum.Enum):
    STARTED = "started"
    PROGRESS = "progress"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


class SkillEvent(Message, frozen=True, kw_only=True):
    skill_id: str
    status: SkillStatus
    step: int
    progress: float = 0.0  # 0..1
    reason: str = ""  # for FAILED: what went wrong, e.g. "cup1 not within gripper reach"
    action: str = ""
    args: tuple[str, ...] = ()


class SkillCancel(Message, frozen=True, kw_only=True):
    """Stop the skill `skill_id` if it still runs: it ends FAILED ("cancelled"), with no
    effects. Cancelling a skill that already ended is answered NOT_FOUND."""

    skill_id: str


class SkillCancelled(Message, frozen=True, kw_only=True):
    skill_id: str
    step: int  # sim step at which it stopped


SIM_SKILL: Topic[SkillCall, SkillAccepted] = Topic(
    "sim/skill",
    SkillCall,
    kind=Kind.QUERYABLE,
    reply=SkillAccepted,
    doc="skill call -> accepted or typed error",
)
SIM_SKILL_EVENTS: Topic[SkillEvent, None] = Topic(
    "sim/skill/events", SkillEvent, doc="skill lifecycle"
)
SIM_SKILL_CANCEL: Topic[SkillCancel, SkillCancelled] = Topic(
    "sim/skill/cancel",
    SkillCancel,
    kind=Kind.QUERYABLE,
    reply=SkillCancelled,
    doc="stop a running skill",
)
