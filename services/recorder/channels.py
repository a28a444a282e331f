"""Which MCAP channel, encoding and schema a recorded key gets.

Rules (one channel per concrete key and payload kind; the topic is the key itself, so a
replay can put each message back where it came from):
- JSON on a key of the table (`schemas.catalogue`): encoding `json`, schema `jsonschema`
  named by `schema_name` of the topic's type; the topics in Foxglove's well-known layouts
  use Foxglove's schemas instead (camera images `foxglove.CompressedImage`, `sim/tf`
  `foxglove.FrameTransforms`, `sim/scene` `foxglove.SceneUpdate`), so Foxglove shows
  them as images and as the 3D scene.
- JSON on a key outside the table: encoding `json` without a schema.
- RAW payloads (on any key): encoding `RAW_ENCODING`, no schema; the bytes are kept as
  they came. A key may thus have two channels, one per kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import msgspec
from mcap.well_known import MessageEncoding, SchemaEncoding

from schemas.camera import CAMERA_IMAGE
from schemas.catalogue import topic_for_key
from schemas.jsonschema import json_schema, schema_name
from schemas.perception import PERCEPTION_SCENE
from schemas.scene3d import SIM_SCENE, SIM_TF
from services.recorder.payload import PayloadKind
from services.recorder.wellknown import (
    COMPRESSED_IMAGE_SCHEMA,
    FOXGLOVE_COMPRESSED_IMAGE,
    FOXGLOVE_FRAME_TRANSFORMS,
    FOXGLOVE_SCENE_UPDATE,
    FRAME_TRANSFORMS_SCHEMA,
    SCENE_UPDATE_SCHEMA,
)

JSON_ENCODING = MessageEncoding.JSON
JSONSCHEMA_ENCODING = SchemaEncoding.JSONSchema
RAW_ENCODING = "application/octet-stream"  # not in the MCAP registry: opaque bytes


# Topic path -> the Foxglove schema (name, JSON Schema) its messages are recorded with.
WELL_KNOWN = {
    CAMERA_IMAGE.path: (FOXGLOVE_COMPRESSED_IMAGE, COMPRESSED_IMAGE_SCHEMA),
    SIM_TF.path: (FOXGLOVE_FRAME_TRANSFORMS, FRAME_TRANSFORMS_SCHEMA),
    SIM_SCENE.path: (FOXGLOVE_SCENE_UPDATE, SCENE_UPDATE_SCHEMA),
    PERCEPTION_SCENE.path: (FOXGLOVE_SCENE_UPDATE, SCENE_UPDATE_SCHEMA),
}


@dataclass(frozen=True, slots=True)
class SchemaSpec:
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True, slots=True)
class ChannelSpec:
    topic: str
    message_encoding: str
    schema: SchemaSpec | None  # None: schemaless


def channel_for(key: str, kind: PayloadKind) -> ChannelSpec:
    """The channel that payloads of `kind` on concrete `key` are recorded on."""
    if kind is PayloadKind.RAW:
        return ChannelSpec(key, RAW_ENCODING, None)
    topic = topic_for_key(key)
    if topic is None:
        return ChannelSpec(key, JSON_ENCODING, None)
    well_known = WELL_KNOWN.get(topic.path)
    if well_known is not None:
        name, body = well_known
        schema = SchemaSpec(name, JSONSCHEMA_ENCODING, msgspec.json.encode(body))
    else:
        schema = SchemaSpec(
            schema_name(topic.type),
            JSONSCHEMA_ENCODING,
            msgspec.json.encode(json_schema(topic.type)),
        )
    return ChannelSpec(key, JSON_ENCODING, schema)
