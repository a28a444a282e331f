"""Foxglove's well-known schemas that recorded channels use, as JSON Schema.

`foxglove-sdk` (the wheel) ships the well-known schemas as protobuf descriptors only
(`foxglove.messages.CompressedImage.get_schema()` has encoding `protobuf`), while our wire
is JSON; so the JSON Schema of each layout is derived from the installed SDK's descriptor
(services/recorder/foxglove_layouts.py). Foxglove picks its image panel and its 3D scene
by the schema *name*; fields a message carries beyond the layout (`stamp_ns`, `step`) are
allowed by the schemas and shown as they are.
"""

from __future__ import annotations

import warnings
from typing import Any

from services.recorder.foxglove_layouts import layout_schema

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)  # foxglove.schemas, not ours
    import foxglove.messages

FOXGLOVE_COMPRESSED_IMAGE = "foxglove.CompressedImage"
FOXGLOVE_FRAME_TRANSFORMS = "foxglove.FrameTransforms"
FOXGLOVE_SCENE_UPDATE = "foxglove.SceneUpdate"


def foxglove_schema(name: str) -> dict[str, Any]:
    """The JSON Schema of Foxglove's well-known `name` (`foxglove.SceneUpdate`)."""
    message = getattr(foxglove.messages, name.removeprefix("foxglove."), None)
    if message is None:
        raise ValueError(f"foxglove-sdk has no well-known message {name}")
    descriptor = message.get_schema()
    if descriptor.name != name or descriptor.encoding != "protobuf":
        raise ValueError(f"{name}: the SDK gives {descriptor.name} as {descriptor.encoding}")
    return layout_schema(name, bytes(descriptor.data))


COMPRESSED_IMAGE_SCHEMA = foxglove_schema(FOXGLOVE_COMPRESSED_IMAGE)
FRAME_TRANSFORMS_SCHEMA = foxglove_schema(FOXGLOVE_FRAME_TRANSFORMS)
SCENE_UPDATE_SCHEMA = foxglove_schema(FOXGLOVE_SCENE_UPDATE)
