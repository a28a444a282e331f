"""The writer over an in-memory bus, read back with the `mcap` package itself."""

from __future__ import annotations

import collections
import inspect
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import foxglove.messages
import pytest
from mcap.reader import make_reader

from schemas.base import Kind, Topic
from schemas.camera import CAMERA_IMAGE
from schemas.catalogue import TOPICS
from schemas.scene3d import SIM_SCENE, SIM_TF
from services.recorder.channels import JSON_ENCODING, RAW_ENCODING, WELL_KNOWN, channel_for
from services.recorder.errors import RecorderError
from services.recorder.payload import PayloadKind
from services.recorder.provenance import UNKNOWN, package_versions
from services.recorder.wellknown import (
    COMPRESSED_IMAGE_SCHEMA,
    FOXGLOVE_COMPRESSED_IMAGE,
    FOXGLOVE_FRAME_TRANSFORMS,
    FOXGLOVE_SCENE_UPDATE,
    foxglove_schema,
)
from services.recorder.writer import RunWriter
from tests.recorder.runs import (
    GARBAGE,
    METADATA,
    NAMESPACE,
    UNKNOWN_KEY,
    record_over_memory_bus,
    sample_run,
)


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("recorder") / "run.mcap"
    record_over_memory_bus(path, sample_run())
    return path


def test_every_message_comes_back_as_sent_with_its_sim_stamp(recording: Path) -> None:
    sent = sample_run()
    with recording.open("rb") as stream:
        read = list(make_reader(stream).iter_messages(log_time_order=False))
    assert [(c.topic, m.data) for _, c, m in read] == [(s.key, s.payload) for s in sent]
    assert [m.log_time for _, _, m in read] == [s.log_time_ns for s in sent]
    assert all(m.publish_time == m.log_time for _, _, m in read)


def test_sequence_counts_each_channel_from_zero(recording: Path) -> None:
    with recording.open("rb") as stream:
        read = list(make_reader(stream).iter_messages(log_time_order=False))
    by_channel: dict[int, list[int]] = collections.defaultdict(list)
    for _, channel, message in read:
        by_channel[channel.id].append(message.sequence)
    assert all(seqs == list(range(len(seqs))) for seqs in by_channel.values())


def test_channels_encodings_and_schemas(recording: Path) -> None:
    with recording.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and summary.statistics is not None
    channels = {
        (c.topic, c.message_encoding): summary.schemas.get(c.schema_id)
        for c in summary.channels.values()
    }
    clock = channels[(f"refplan/{NAMESPACE}/sim/clock", JSON_ENCODING)]
    image = channels[(f"refplan/{NAMESPACE}/sim/camera/front/image", JSON_ENCODING)]
    log = channels[(f"refplan/{NAMESPACE}/log/kb", JSON_ENCODING)]
    assert clock is not None and clock.name == "refplan.clock.Clock"
    assert image is not None and image.name == FOXGLOVE_COMPRESSED_IMAGE
    assert json.loads(image.data) == COMPRESSED_IMAGE_SCHEMA
    assert log is not None and log.name == "refplan.log.LogRecord"
    for schema in (clock, image, log):
        assert schema.encoding == "jsonschema"
        _assert_foxglove_shaped(json.loads(schema.data))
    # Outside the table: schemaless json; garbage: raw bytes on its own channel.
    assert channels[(UNKNOWN_KEY, JSON_ENCODING)] is None
    assert channels[(UNKNOWN_KEY, RAW_ENCODING)] is None
    assert channels[(f"refplan/{NAMESPACE}/sim/clock", RAW_ENCODING)] is None
    counts = summary.statistics.channel_message_counts
    by_key = {(c.topic, c.message_encoding): counts[c.id] for c in summary.channels.values()}
    assert by_key[(f"refplan/{NAMESPACE}/sim/clock", JSON_ENCODING)] == 30
    assert by_key[(f"refplan/{NAMESPACE}/sim/camera/front/image", JSON_ENCODING)] == 3
    assert len(summary.schemas) == 4  # clock, image, delta, log: one record each
    assert summary.chunk_indexes, "the file is chunked and indexed"


def test_metadata_records(recording: Path) -> None:
    with recording.open("rb") as stream:
        metadata = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    assert metadata == METADATA


def test_package_versions_name_the_pinned_dependencies() -> None:
    versions = package_versions()
    assert versions["mcap"] == "1.6.0" and versions["foxglove-sdk"] == "0.30.3"
    assert "pytest" not in versions  # a dev extra, not a runtime dependency
    assert UNKNOWN not in versions.values()


@pytest.mark.parametrize("topic", [t for t in TOPICS if t.kind is Kind.PUB], ids=lambda t: t.path)
def test_every_published_topic_gets_a_foxglove_shaped_schema(topic: Topic) -> None:
    key = topic.key(NAMESPACE, *["x"] * topic.path.count("*"))
    spec = channel_for(key, PayloadKind.JSON)
    assert spec.schema is not None
    _assert_foxglove_shaped(json.loads(spec.schema.data))


def _titled(schema: Any) -> Iterator[dict[str, Any]]:
    """Every object layout in `schema` that has a title, the schema itself included."""
    if isinstance(schema, dict):
        if "title" in schema and "properties" in schema:
            yield schema
        for value in schema.values():
            yield from _titled(value)
    elif isinstance(schema, list):
        for value in schema:
            yield from _titled(value)


@pytest.mark.parametrize("name", [name for name, _ in WELL_KNOWN.values()])
def test_our_foxglove_schemas_match_the_installed_foxglove_sdk_level_by_level(name: str) -> None:
    """Each layout in the JSON Schema has the fields of the SDK's message class of its
    title (`time` and `duration` are the SDK's Timestamp and Duration)."""
    schema = foxglove_schema(name)
    assert getattr(foxglove.messages, name.removeprefix("foxglove.")).get_schema().name == name
    layouts = list(_titled(schema))
    assert len(layouts) > 1
    for layout in layouts:
        title = layout["title"]
        sdk_name = {"time": "Timestamp", "duration": "Duration"}.get(title)
        sdk = getattr(foxglove.messages, sdk_name or title.removeprefix("foxglove."))
        fields = set(inspect.signature(sdk).parameters)
        assert set(layout["properties"]) == fields, title


def test_the_foxglove_topics_are_recorded_with_foxglove_schemas() -> None:
    for path, (name, body) in WELL_KNOWN.items():
        spec = channel_for(f"refplan/{NAMESPACE}/{path.replace('*', 'front')}", PayloadKind.JSON)
        assert spec.schema is not None and spec.schema.name == name
        assert json.loads(spec.schema.data) == body
    assert WELL_KNOWN[SIM_TF.path][0] == FOXGLOVE_FRAME_TRANSFORMS
    assert WELL_KNOWN[SIM_SCENE.path][0] == FOXGLOVE_SCENE_UPDATE
    assert WELL_KNOWN[CAMERA_IMAGE.path][0] == FOXGLOVE_COMPRESSED_IMAGE


def test_a_recording_is_never_overwritten(recording: Path) -> None:
    with pytest.raises(RecorderError, match="exists already"):
        RunWriter.create(recording, metadata={})


def test_garbage_is_kept_byte_for_byte(recording: Path) -> None:
    with recording.open("rb") as stream:
        raw = [
            m.data
            for _, c, m in make_reader(stream).iter_messages()
            if c.message_encoding == RAW_ENCODING
        ]
    assert raw == [GARBAGE, GARBAGE]


def _assert_foxglove_shaped(schema: dict[str, Any]) -> None:
    assert schema["type"] == "object"
    assert "$ref" not in schema
    assert isinstance(schema["properties"], dict) and schema["properties"]


def test_a_descriptor_set_that_is_not_protobuf_is_refused_with_the_reason() -> None:
    from services.recorder.foxglove_layouts import DescriptorError, layout_schema

    good = bytes(foxglove.messages.FrameTransforms.get_schema().data)
    with pytest.raises(DescriptorError, match="past the end"):
        layout_schema("foxglove.FrameTransforms", b"\x0a\xff")  # a length never ending
    with pytest.raises(DescriptorError, match=r"no message \.foxglove\.Nothing"):
        layout_schema("foxglove.Nothing", good)
