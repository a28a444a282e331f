"""Foxglove's well-known schemas that recorded channels use, as JSON Schema.

`foxglove-sdk` (the wheel) ships the well-known schemas as protobuf descriptors only
(`foxglove.messages.CompressedImage.get_schema()` has encoding `protobuf`), while our wire
is JSON; so the JSON Schemas of the same layouts, as Foxglove publishes them in the SDK's
repository, are kept beside this module (foxglove_schemas/, see its README; a test
compares their fields with the installed SDK). Foxglove picks its image panel and its 3D
scene by the schema *name*; fields a message carries beyond the layout (`stamp_ns`,
`step`) are allowed by the schemas and shown as they are.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

FOXGLOVE_COMPRESSED_IMAGE = "foxglove.CompressedImage"
FOXGLOVE_FRAME_TRANSFORMS = "foxglove.FrameTransforms"
FOXGLOVE_SCENE_UPDATE = "foxglove.SceneUpdate"

SCHEMA_FOLDER = Path(__file__).parent / "foxglove_schemas"


def foxglove_schema(name: str) -> dict[str, Any]:
    """The JSON Schema of Foxglove's well-known `name` (`foxglove.SceneUpdate`), as shipped."""
    schema: dict[str, Any] = json.loads(
        (SCHEMA_FOLDER / f"{name.removeprefix('foxglove.')}.json").read_text()
    )
    if schema.get("title") != name:
        raise ValueError(f"{SCHEMA_FOLDER}: the schema of {name} is titled {schema.get('title')!r}")
    return schema


COMPRESSED_IMAGE_SCHEMA = foxglove_schema(FOXGLOVE_COMPRESSED_IMAGE)
FRAME_TRANSFORMS_SCHEMA = foxglove_schema(FOXGLOVE_FRAME_TRANSFORMS)
SCENE_UPDATE_SCHEMA = foxglove_schema(FOXGLOVE_SCENE_UPDATE)
