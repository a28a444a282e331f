"""Foxglove's JSON Schemas (as the recorder writes them) compiled once, to validate
messages against: `validator(FOXGLOVE_SCENE_UPDATE)(json.loads(payload))` raises
`fastjsonschema.JsonSchemaException` naming the failing path. And the world pose of a
frame, composed from a `FrameTransforms` as a viewer does."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import fastjsonschema
import sapien

from schemas.scene3d import WORLD_FRAME, FrameTransforms
from services.recorder.wellknown import foxglove_schema


@functools.cache
def validator(name: str) -> Callable[[Any], Any]:
    return fastjsonschema.compile(foxglove_schema(name))


def world_pose(tf: FrameTransforms, frame: str) -> sapien.Pose:
    """The pose of `frame` in `world`, composed along its parents' chain."""
    by_child = {t.child_frame_id: t for t in tf.transforms}
    pose = sapien.Pose()
    while frame != WORLD_FRAME:
        t = by_child[frame]
        r = t.rotation
        local = sapien.Pose(
            [t.translation.x, t.translation.y, t.translation.z], [r.w, r.x, r.y, r.z]
        )
        pose, frame = local * pose, t.parent_frame_id
    return pose
