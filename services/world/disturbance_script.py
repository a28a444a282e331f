"""The disturbance script: a TOML file of `[[disturbances]]` the robot arms at start-up.

    [[disturbances]]
    disturbance_id = "person-moves-cup"
    change = { type = "MoveObject", object = "cup1", to = "shelf-right" }
    when = { type = "OnSkill", action = "grasp", args = ["omnirob", "cup1"], status = "started" }

Rule: the file is a config, so unknown keys are refused at every level (a misspelled
`whne` must not silently mean "at the next step") and alternatives are checked (`type`
of a change or trigger, a skill `status`); the error names the file, the key and the
value. The Structs here mirror the wire's `Disturbance` (which, as a wire type, accepts
unknown fields) and convert to it.
"""

from __future__ import annotations

from pathlib import Path

import msgspec

from schemas.camera import Pose
from schemas.disturb import AddObject, AtStep, Disturbance, MoveObject, OnSkill, RemoveObject
from schemas.skills import SkillStatus
from services.runtime.config import load_toml


class _Strict(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    pass


class PoseEntry(_Strict, frozen=True):
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


class MoveObjectEntry(_Strict, frozen=True, tag="MoveObject"):
    object: str
    to: str = ""
    pose: PoseEntry | None = None


class RemoveObjectEntry(_Strict, frozen=True, tag="RemoveObject"):
    object: str


class AddObjectEntry(_Strict, frozen=True, tag="AddObject"):
    object: str
    object_type: str
    to: str = ""
    pose: PoseEntry | None = None


class AtStepEntry(_Strict, frozen=True, tag="AtStep"):
    step: int


class OnSkillEntry(_Strict, frozen=True, tag="OnSkill"):
    action: str
    args: tuple[str, ...] = ()
    status: SkillStatus = SkillStatus.STARTED


class DisturbanceEntry(_Strict, frozen=True):
    disturbance_id: str
    change: MoveObjectEntry | RemoveObjectEntry | AddObjectEntry
    when: AtStepEntry | OnSkillEntry | None = None  # None: at the next step boundary


class DisturbanceScript(_Strict, frozen=True):
    disturbances: tuple[DisturbanceEntry, ...] = ()


def load_script(path: Path) -> tuple[Disturbance, ...]:
    """The script's disturbances, in file order; raises ConfigError naming file, key, value."""
    script = load_toml(path, DisturbanceScript)
    return tuple(_disturbance(entry) for entry in script.disturbances)


def _pose(entry: PoseEntry | None) -> Pose | None:
    return None if entry is None else Pose(position=entry.position, orientation=entry.orientation)


def _disturbance(entry: DisturbanceEntry) -> Disturbance:
    change: MoveObject | RemoveObject | AddObject
    match entry.change:
        case MoveObjectEntry(object=obj, to=to, pose=pose):
            change = MoveObject(object=obj, to=to, pose=_pose(pose))
        case RemoveObjectEntry(object=obj):
            change = RemoveObject(object=obj)
        case AddObjectEntry(object=obj, object_type=object_type, to=to, pose=pose):
            change = AddObject(object=obj, object_type=object_type, to=to, pose=_pose(pose))
    when: AtStep | OnSkill | None
    match entry.when:
        case AtStepEntry(step=step):
            when = AtStep(step=step)
        case OnSkillEntry(action=action, args=args, status=status):
            when = OnSkill(action=action, args=args, status=status)
        case None:
            when = None
    return Disturbance(disturbance_id=entry.disturbance_id, change=change, when=when)


def fired_on(
    pending: list[Disturbance], action: str, args: tuple[str, ...], status: SkillStatus
) -> list[Disturbance]:
    """The pending disturbances a skill event sets off: those waiting `OnSkill` of this
    action and status, and of these arguments if they name any."""
    return [
        d
        for d in pending
        if isinstance(d.when, OnSkill)
        and d.when.action == action
        and d.when.status is status
        and (not d.when.args or tuple(d.when.args) == tuple(args))
    ]
