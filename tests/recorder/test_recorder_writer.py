"""The writer over an in-memory bus, read back with the `mcap` package itself."""

from __future__ import annotations

import collections
import inspect
import json
from pathlib import Path
from typing import Any

import foxglove.messages
import pytest
from mcap.reader import make_reader

from schemas.base import Kind, Topic
from schemas.catalogue import TOPICS
from services.recorder.channels import JSON_ENCODING, RAW_ENCODING, channel_for
from services.recorder.errors import RecorderError
from services.recorder.payload import PayloadKind
from services.recorder.provenance import UNKNOWN, package_versions
from services.recorder.wellknown import COMPRESSED_IMAGE_SCHEMA, FOXGLOVE_COMPRESSED_IMAGE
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


def test_our_compressed_image_schema_matches_the_installed_foxglove_sdk() -> None:
    sdk = foxglove.messages.CompressedImage
    assert sdk.get_schema().name == FOXGLOVE_COMPRESSED_IMAGE
    fields = set(inspect.signature(sdk).parameters)
    assert set(COMPRESSED_IMAGE_SCHEMA["properties"]) == fields
    assert set(COMPRESSED_IMAGE_SCHEMA["properties"]["timestamp"]["properties"]) == {"sec", "nsec"}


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
