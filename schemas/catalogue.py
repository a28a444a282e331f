"""The key-expression table: every topic of the system, in one place.

Each topic is defined beside its message type (in the module of that type); this module
only collects them, so tools (recorder, viewers, tests) can enumerate the wire.
"""

from __future__ import annotations

from typing import Any

from schemas.base import KEY_ROOT, Topic
from schemas.camera import CAMERA_IMAGE, CAMERA_INFO
from schemas.clock import CLOCK
from schemas.disturb import SIM_DISTURB
from schemas.execution import EXECUTOR_EVENTS, EXECUTOR_GOAL
from schemas.goals import GOALS_MENU, GOALS_SESSION, GOALS_SESSION_OWNER
from schemas.health import HEALTH
from schemas.log import LOG
from schemas.perception import PERCEPTION_OBJECTS, PERCEPTION_SCENE
from schemas.plans import PLANNER_PLAN
from schemas.plantree import PLANNER_TREE
from schemas.recorder import RECORDER_STATUS, RECORDER_STATUS_QUERY
from schemas.rpc import RPC_EXCHANGE
from schemas.scene3d import SIM_SCENE, SIM_TF
from schemas.sim import SIM_INPUT, SIM_TRUTH
from schemas.skills import SIM_SKILL, SIM_SKILL_CANCEL, SIM_SKILL_EVENTS
from schemas.supervisor import SUPERVISOR_STATUS
from schemas.taken import TAKEN_INPUTS
from schemas.world import KB_DELTA, KB_QUERY, KB_STATE, KB_UPDATE

TOPICS: tuple[Topic[Any, Any], ...] = (
    CLOCK,
    CAMERA_IMAGE,
    CAMERA_INFO,
    SIM_SKILL,
    SIM_SKILL_EVENTS,
    SIM_SKILL_CANCEL,
    SIM_DISTURB,
    SIM_TRUTH,
    SIM_INPUT,
    SIM_TF,
    SIM_SCENE,
    PERCEPTION_OBJECTS,
    PERCEPTION_SCENE,
    KB_STATE,
    KB_DELTA,
    KB_QUERY,
    KB_UPDATE,
    GOALS_SESSION,
    GOALS_MENU,
    GOALS_SESSION_OWNER,
    PLANNER_PLAN,
    PLANNER_TREE,
    EXECUTOR_GOAL,
    EXECUTOR_EVENTS,
    SUPERVISOR_STATUS,
    RECORDER_STATUS,
    RECORDER_STATUS_QUERY,
    RPC_EXCHANGE,
    TAKEN_INPUTS,
    HEALTH,
    LOG,
)


def split_key(key: str) -> tuple[str, str] | None:
    """`refplan/<ns>/<path>` -> (ns, path); None for keys outside the project's prefix."""
    parts = key.split("/", 2)
    if len(parts) < 3 or parts[0] != KEY_ROOT:
        return None
    return parts[1], parts[2]


def _path_matches(pattern: str, path: str) -> bool:
    pattern_chunks, path_chunks = pattern.split("/"), path.split("/")
    return len(pattern_chunks) == len(path_chunks) and all(
        p in ("*", c) for p, c in zip(pattern_chunks, path_chunks, strict=True)
    )


def topic_for_key(key: str) -> Topic[Any, Any] | None:
    """The topic a concrete key belongs to (`refplan/default/sim/camera/front/image`)."""
    split = split_key(key)
    if split is None:
        return None
    for topic in TOPICS:
        if _path_matches(topic.path, split[1]):
            return topic
    return None
