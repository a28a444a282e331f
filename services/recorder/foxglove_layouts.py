"""JSON Schemas of Foxglove's well-known messages, derived from the protobuf descriptors the
installed `foxglove-sdk` ships (`foxglove.messages.<Name>.get_schema()`).

Our wire is JSON, and Foxglove reads a JSON channel with a JSON Schema titled by the
well-known name; the SDK wheel carries each layout only as a serialized protobuf
`FileDescriptorSet`. This module reads that set (the few descriptor fields a layout needs,
decoded from protobuf's wire format) and writes the layout as JSON Schema the way
Foxglove's JSON encoding reads it:
- a `foxglove.X` message is an object titled `foxglove.X`, every field required;
- `google.protobuf.Timestamp` / `Duration` are objects `time` / `duration` of `sec` and
  `nsec`;
- repeated fields are arrays, bytes are base64 strings, enums are integers.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass
from typing import Any

# FieldDescriptorProto.Type values (descriptor.proto)
_NUMBER = {1, 2}  # double, float
_INTEGER = {3, 4, 5, 6, 7, 13, 15, 16, 17, 18}
_BOOL, _STRING, _MESSAGE, _BYTES, _ENUM = 8, 9, 11, 12, 14
_REPEATED = 3  # FieldDescriptorProto.Label

_TIMES = {
    ".google.protobuf.Timestamp": ("time", "nsec", 999_999_999),
    ".google.protobuf.Duration": ("duration", "nsec", 999_999_999),
}


class DescriptorError(ValueError):
    """A descriptor set that does not read as protobuf's wire format says."""


@dataclass(frozen=True, slots=True)
class Field:
    name: str
    kind: int
    repeated: bool
    type_name: str  # ".foxglove.Pose" for messages and enums


def _varint(data: bytes, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        if at >= len(data):
            raise DescriptorError("a varint runs past the end")
        byte = data[at]
        value |= (byte & 0x7F) << shift
        at += 1
        if not byte & 0x80:
            return value, at
        shift += 7


def _records(data: bytes) -> list[tuple[int, int | bytes]]:
    """The (field number, value) pairs of one protobuf message: varints as ints,
    length-delimited fields as bytes (fixed-width ones skipped: no layout needs them)."""
    found: list[tuple[int, int | bytes]] = []
    at = 0
    while at < len(data):
        key, at = _varint(data, at)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, at = _varint(data, at)
            found.append((number, value))
        elif wire == 2:
            length, at = _varint(data, at)
            found.append((number, data[at : at + length]))
            at += length
        elif wire in (1, 5):
            at += 8 if wire == 1 else 4
        else:
            raise DescriptorError(f"wire type {wire} of field {number}")
    return found


def _text(value: int | bytes) -> str:
    if not isinstance(value, bytes):
        raise DescriptorError(f"expected a string, got {value!r}")
    return value.decode()


def _messages(descriptor_set: bytes) -> dict[str, list[Field]]:
    """Every message of the set by full name (".foxglove.Pose") with its fields."""
    messages: dict[str, list[Field]] = {}

    def read_message(data: bytes, scope: str) -> None:
        name, fields = "", []
        nested: list[bytes] = []
        for number, value in _records(data):
            if number == 1:
                name = _text(value)
            elif number == 2 and isinstance(value, bytes):
                fields.append(_field(value))
            elif number == 3 and isinstance(value, bytes):
                nested.append(value)
        full = f"{scope}.{name}"
        messages[full] = fields
        for inner in nested:
            read_message(inner, full)

    for number, file in _records(descriptor_set):
        if number != 1 or not isinstance(file, bytes):
            continue
        package = ""
        bodies: list[bytes] = []
        for field_number, value in _records(file):
            if field_number == 2:
                package = _text(value)
            elif field_number == 4 and isinstance(value, bytes):
                bodies.append(value)
        for body in bodies:
            read_message(body, f".{package}" if package else "")
    return messages


def _field(data: bytes) -> Field:
    values = dict(_records(data))
    return Field(
        name=_text(values.get(1, b"")),
        kind=int(values.get(5, 0)),
        repeated=values.get(4) == _REPEATED,
        type_name=_text(values.get(6, b"")),
    )


def _schema(messages: dict[str, list[Field]], full_name: str) -> dict[str, Any]:
    if full_name in _TIMES:
        title, fraction, most = _TIMES[full_name]
        return {
            "type": "object",
            "title": title,
            "properties": {
                "sec": {"type": "integer"},
                fraction: {"type": "integer", "minimum": 0, "maximum": most},
            },
            "required": ["sec", fraction],
        }
    fields = messages.get(full_name)
    if fields is None:
        raise DescriptorError(f"the descriptor set has no message {full_name}")
    properties = {f.name: _field_schema(messages, f) for f in fields}
    return {
        "type": "object",
        "title": full_name.lstrip("."),
        "properties": properties,
        "required": list(properties),
    }


def _field_schema(messages: dict[str, list[Field]], field: Field) -> dict[str, Any]:
    one: dict[str, Any]
    if field.kind in _NUMBER:
        one = {"type": "number"}
    elif field.kind in _INTEGER or field.kind == _ENUM:
        one = {"type": "integer"}
    elif field.kind == _BOOL:
        one = {"type": "boolean"}
    elif field.kind == _STRING:
        one = {"type": "string"}
    elif field.kind == _BYTES:
        one = {"type": "string", "contentEncoding": "base64"}
    elif field.kind == _MESSAGE:
        one = _schema(messages, field.type_name)
    else:
        raise DescriptorError(f"field {field.name}: protobuf type {field.kind}")
    return {"type": "array", "items": one} if field.repeated else one


@functools.cache
def _layout_of(name: str, descriptor_set: bytes) -> dict[str, Any]:
    return _schema(_messages(descriptor_set), f".{name}")


def layout_schema(name: str, descriptor_set: bytes) -> dict[str, Any]:
    """The JSON Schema of message `name` (`foxglove.SceneUpdate`) of `descriptor_set`."""
    return copy.deepcopy(_layout_of(name, descriptor_set))
