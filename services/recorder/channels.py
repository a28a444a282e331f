"""Which MCAP channel, encoding and schema a recorded key gets.

Rules (one channel per concrete key and payload kind; the topic is the key itself, so a
replay can put each message back where it came from):
- JSON on a key of the table (`schemas.catalogue`): encoding `json`, schema `jsonschema`
  named by `schema_name` of the topic's type; camera images use Foxglove's well-known
  `foxglove.CompressedImage` schema instead, so Foxglove shows them as images.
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
from services.recorder.payload import PayloadKind
from services.recorder.wellknown import COMPRESSED_IMAGE_SCHEMA, FOXGLOVE_COMPRESSED_IMAGE

JSON_ENCODING = MessageEncoding.JSON
JSONSCHEMA_ENCODING = SchemaEncoding.JSONSchema
RAW_ENCODING = "application/octet-stream"  # not in the MCAP registry: opaque bytes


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
    if topic == CAMERA_IMAGE:
        schema = SchemaSpec(
            FOXGLOVE_COMPRESSED_IMAGE,
            JSONSCHEMA_ENCODING,
            msgspec.json.encode(COMPRESSED_IMAGE_SCHEMA),
        )
    else:
        schema = SchemaSpec(
            schema_name(topic.type),
            JSONSCHEMA_ENCODING,
            msgspec.json.encode(json_schema(topic.type)),
        )
    return ChannelSpec(key, JSON_ENCODING, schema)
