"""Every wire type round-trips, exports a Foxglove-ready schema, and evolves safely.

Instances are built from each type's own field descriptions (msgspec.inspect), so a type
added to the table is covered without editing this file.
"""

from __future__ import annotations

import json
import os
import typing
from pathlib import Path

import msgspec
import msgspec.inspect as mi
import pytest

from schemas.base import Message
from schemas.catalogue import TOPICS, topic_for_key
from schemas.jsonschema import json_schema
from services.runtime.codec import decode, encode

GOLDEN = Path(__file__).parent / "golden"
WRITE_GOLDEN_ENV = "REFPLAN_WRITE_GOLDEN"


def golden_path(message_type: typing.Any) -> Path:
    return (
        GOLDEN / f"{message_type.__module__.removeprefix('schemas.')}.{message_type.__name__}.json"
    )


def example(info: mi.Type) -> typing.Any:
    """A deterministic non-trivial value of a msgspec type description."""
    match info:
        case mi.StructType():
            return info.cls(**{f.name: example(f.type) for f in info.fields})
        case mi.UnionType():
            members = [t for t in info.types if not isinstance(t, mi.NoneType)]
            return example(members[0])
        case mi.EnumType():
            return next(iter(info.cls))
        case mi.IntType():
            return 7
        case mi.FloatType():
            return 0.5
        case mi.StrType():
            return "s"
        case mi.BoolType():
            return True
        case mi.BytesType():
            return b"\x00\xff"
        case mi.NoneType():
            return None
        case mi.AnyType():
            return {"any": ["json"]}
        case mi.ListType() | mi.VarTupleType():
            value = [example(info.item_type)]
            return value if isinstance(info, mi.ListType) else tuple(value)
        case mi.TupleType():
            return tuple(example(t) for t in info.item_types)
        case mi.DictType():
            return {example(info.key_type): example(info.value_type)}
        case _:
            raise TypeError(f"no example for {info!r}")


def wire_types() -> list[typing.Any]:
    """Every concrete message type on the wire: topic types, replies, union members."""
    found: dict[str, typing.Any] = {}
    for topic in TOPICS:
        for declared in (topic.type, topic.reply):
            for t in typing.get_args(declared) or (declared,):
                if t is not None:
                    found[f"{t.__module__}.{t.__name__}"] = t
    return [found[k] for k in sorted(found)]


TYPES = wire_types()
IDS = [t.__name__ for t in TYPES]


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_round_trip(message_type: typing.Any) -> None:
    message = example(mi.type_info(message_type))
    assert decode(encode(message), message_type) == message


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_wire_types_are_frozen_keyword_only_messages(message_type: typing.Any) -> None:
    info = mi.type_info(message_type)
    assert issubclass(message_type, Message)
    assert message_type.__struct_config__.frozen
    with pytest.raises(TypeError, match="positional"):
        message_type(*[example(f.type) for f in info.fields])
    assert not info.forbid_unknown_fields, "wire types must accept unknown fields"
    assert not info.array_like, "recorded types keep field names (viewers show them)"


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_new_writer_old_reader_unknown_fields_are_ignored(message_type: typing.Any) -> None:
    message = example(mi.type_info(message_type))
    raw = json.loads(encode(message))
    raw["field_added_in_a_later_version"] = {"nested": [1, 2]}
    assert decode(json.dumps(raw).encode(), message_type) == message


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_old_writer_new_reader_golden_messages_still_decode(message_type: typing.Any) -> None:
    """Golden files hold messages as first published; a change that makes one of them
    undecodable (a removed field, a new field without default) breaks this test."""
    golden = golden_path(message_type)
    if not golden.exists() and os.environ.get(WRITE_GOLDEN_ENV):
        golden.parent.mkdir(exist_ok=True)
        golden.write_bytes(msgspec.json.format(encode(example(mi.type_info(message_type)))) + b"\n")
    assert golden.exists(), f"new wire type: run with {WRITE_GOLDEN_ENV}=1 once, commit {golden}"
    decode(golden.read_bytes(), message_type)


def shape(value: typing.Any, path: str = "$") -> frozenset[str]:
    """The JSON paths of a message (with the values of its tag fields): two messages have
    the same shape when they are written in the same form."""
    if isinstance(value, dict):
        paths = {path}
        for key, item in value.items():
            tag = f"={item}" if key in ("type", "kind") else ""
            paths |= shape(item, f"{path}.{key}{tag}")
        return frozenset(paths)
    if isinstance(value, list):
        return frozenset({path}).union(*(shape(v, f"{path}[]") for v in value))
    return frozenset({path})


def published_forms(message_type: typing.Any) -> list[Path]:
    """The first published form, then each later form (`<type>~2.json`, ...)."""
    first = golden_path(message_type)
    later = sorted(
        first.parent.glob(f"{first.stem}~*.json"), key=lambda p: int(p.stem.split("~")[1])
    )
    return [first, *later]


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_every_published_form_still_decodes_and_the_current_one_is_kept(
    message_type: typing.Any,
) -> None:
    """Each change of a type's wire form (a field added, a union) adds a golden file of the
    new form, so readers are held to every form that writers ever published."""
    forms = [f for f in published_forms(message_type) if f.exists()]
    for form in forms:
        decode(form.read_bytes(), message_type)
    current = encode(example(mi.type_info(message_type)))
    if any(shape(json.loads(f.read_bytes())) == shape(json.loads(current)) for f in forms):
        return
    new = golden_path(message_type).with_name(
        f"{golden_path(message_type).stem}~{len(forms) + 1}.json"
    )
    if os.environ.get(WRITE_GOLDEN_ENV):
        new.write_bytes(msgspec.json.format(current) + b"\n")
        return
    pytest.fail(
        f"the wire form of {message_type.__name__} changed: run with {WRITE_GOLDEN_ENV}=1, commit {new.name}"
    )


@pytest.mark.parametrize("message_type", TYPES, ids=IDS)
def test_new_fields_have_defaults_so_minimal_messages_decode(message_type: typing.Any) -> None:
    """Only the fields of the golden message may be required; all later ones need defaults."""
    golden = golden_path(message_type)
    required = {f.name for f in mi.type_info(message_type).fields if f.required}
    assert required <= set(json.loads(golden.read_bytes()))


@pytest.mark.parametrize("topic", TOPICS, ids=[t.path for t in TOPICS])
def test_json_schema_is_foxglove_ready(topic: typing.Any) -> None:
    schema = json_schema(topic.type)
    assert "$ref" not in schema, "Foxglove needs the root schema inline"
    assert schema.get("type") == "object" or "anyOf" in schema
    text = json.dumps(schema)
    for ref in {part.split('"')[0] for part in text.split('"$ref": "#/$defs/')[1:]}:
        assert ref in schema.get("$defs", {}), f"dangling $ref {ref}"


def test_keys_are_spelled_once_and_resolve_to_their_topic() -> None:
    paths = [t.path for t in TOPICS]
    assert len(paths) == len(set(paths))
    for topic in TOPICS:
        concrete = topic.key("ns", *["x"] * topic.path.count("*"))
        assert topic_for_key(concrete) is topic
    assert topic_for_key("elsewhere/default/sim/clock") is None
