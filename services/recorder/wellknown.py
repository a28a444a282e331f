"""Foxglove's well-known schemas that recorded channels use, as JSON Schema.

`foxglove-sdk` ships the well-known schemas as protobuf descriptors only
(`foxglove.messages.CompressedImage.get_schema()` has encoding `protobuf`), while our wire is
JSON; so the JSON Schema of the same layout is written out here, field for field as in
Foxglove's `schemas/jsonschema/CompressedImage.json` of the SDK version pinned in
pyproject.toml (a test compares the field names with the installed SDK). Foxglove picks its
image panel by the schema *name*; fields the message carries beyond the layout (`stamp_ns`,
`step`) are allowed by the schema and shown as they are.
"""

from __future__ import annotations

from typing import Any

FOXGLOVE_COMPRESSED_IMAGE = "foxglove.CompressedImage"

_FOXGLOVE_TIME: dict[str, Any] = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
    },
}

COMPRESSED_IMAGE_SCHEMA: dict[str, Any] = {
    "title": FOXGLOVE_COMPRESSED_IMAGE,
    "description": "A compressed image",
    "type": "object",
    "properties": {
        "timestamp": {**_FOXGLOVE_TIME, "description": "Timestamp of image"},
        "frame_id": {
            "type": "string",
            "description": (
                "Frame of reference for the image. The origin of the frame is the optical "
                "center of the camera. +x points to the right in the image, +y points down, "
                "and +z points into the plane of the image."
            ),
        },
        "data": {
            "type": "string",
            "contentEncoding": "base64",
            "description": "Compressed image data",
        },
        "format": {
            "type": "string",
            "description": "Image format\n\nSupported values: `jpeg`, `png`, `webp`, `avif`",
        },
    },
    "required": ["timestamp", "frame_id", "data", "format"],
}
