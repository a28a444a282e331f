"""Disturbances: changes to the world that no skill makes (a person moves the cup)."""

from __future__ import annotations

import msgspec

from schemas.base import Kind, Message, Topic
from schemas.camera import Pose
from schemas.skills import SkillStatus


class MoveObject(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    object: str
    to: str = ""  # a named place (symbolic), or
    pose: Pose | None = None  # a world pose (simulated)


class RemoveObject(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    object: str


class AddObject(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    object: str
    object_type: str
    to: str = ""
    pose: Pose | None = None


Change = MoveObject | RemoveObject | AddObject


class AtStep(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    step: int


class OnSkill(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    """When a skill of this action (and, if given, these args) reaches `status`."""

    action: str
    args: tuple[str, ...] = ()
    status: SkillStatus = SkillStatus.STARTED


Trigger = AtStep | OnSkill


class Disturbance(Message, frozen=True, kw_only=True):
    disturbance_id: str
    change: Change
    when: Trigger | None = None  # None: at the next step boundary


class DisturbanceAccepted(Message, frozen=True, kw_only=True):
    disturbance_id: str


SIM_DISTURB: Topic[Disturbance, DisturbanceAccepted] = Topic(
    "sim/disturb",
    Disturbance,
    kind=Kind.QUERYABLE,
    reply=DisturbanceAccepted,
    doc="a disturbance to apply, at a step or on a skill event",
)
