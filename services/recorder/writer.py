"""The run's MCAP file: every payload appended as it came, on lazily registered channels.

Rules:
- Chunked and zstd-compressed with *small* chunks (`DEFAULT_CHUNK_SIZE_BYTES`): the `mcap`
  writer holds the open chunk in memory, so a process killed with SIGKILL loses that chunk
  and nothing before it. `flush()` closes the open chunk early (the service calls it on a
  timer, so a quiet system loses at most the last interval); after every message the file
  object is flushed, so whatever the `mcap` writer has emitted is in the OS, not in Python.
- Channels are registered on first use, one per (key, payload kind) (`channels`); schemas
  once per distinct schema, shared by the channels that use it.
- `log_time` and `publish_time` are the payload's sim stamp (`payload.Stamper`), never the
  wall clock; MCAP allows any order and readers sort (ties replay in write order).
  `sequence` counts each channel's messages from 0.
- Metadata records are written first, outside chunks, so they survive a crash.
- `finish()` writes the summary and indexes; a file without them is still readable by
  `recovery`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer

from services.recorder.channels import ChannelSpec, SchemaSpec, channel_for
from services.recorder.errors import RecorderError
from services.recorder.payload import PayloadKind, Stamper, inspect_payload
from services.recorder.provenance import PROJECT_DISTRIBUTION, installed_version

DEFAULT_CHUNK_SIZE_BYTES = 64 * 1024
NO_SCHEMA_ID = 0  # MCAP: a channel with schema id 0 has no schema
MCAP_PROFILE = ""  # no MCAP profile: json channels with jsonschema schemas
LIBRARY = f"refplan-recorder/{installed_version(PROJECT_DISTRIBUTION)}"


@dataclass(slots=True)
class _Channel:
    id: int
    next_sequence: int = 0


class RunWriter:
    """Writes one recording to `stream`; use as a context manager, or call `finish()`."""

    def __init__(
        self,
        stream: IO[bytes],
        *,
        metadata: Mapping[str, Mapping[str, str]],
        chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
    ) -> None:
        if chunk_size_bytes <= 0:
            raise RecorderError(f"chunk size must be > 0 bytes, got {chunk_size_bytes}")
        self._stream = stream
        self._mcap = Writer(stream, chunk_size=chunk_size_bytes, compression=CompressionType.ZSTD)
        self._mcap.start(profile=MCAP_PROFILE, library=LIBRARY)
        for name, record in metadata.items():
            self._mcap.add_metadata(name, dict(record))
        self._stream.flush()
        self._channels: dict[tuple[str, PayloadKind], _Channel] = {}
        self._schema_ids: dict[SchemaSpec, int] = {}
        self._stamper = Stamper()
        self.message_count = 0
        self.finished = False

    @classmethod
    def create(
        cls,
        path: Path,
        *,
        metadata: Mapping[str, Mapping[str, str]],
        chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
    ) -> RunWriter:
        """A writer on a new file at `path` (parent folders made); never overwrites."""
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            stream = path.open("xb")
        except FileExistsError:
            raise RecorderError(f"{path}: a recording of that name exists already") from None
        except OSError as error:
            raise RecorderError(f"{path}: cannot create: {error.strerror}") from None
        return cls(stream, metadata=metadata, chunk_size_bytes=chunk_size_bytes)

    def write(self, key: str, payload: bytes) -> None:
        """Append one payload received on concrete `key`."""
        if self.finished:
            raise RecorderError(f"write on {key!r} after the recording was finished")
        info = inspect_payload(payload)
        log_time_ns = self._stamper.log_time_ns(info)
        channel = self._channel(key, info.kind)
        self._mcap.add_message(
            channel_id=channel.id,
            log_time=log_time_ns,
            data=payload,
            publish_time=log_time_ns,
            sequence=channel.next_sequence,
        )
        channel.next_sequence += 1
        self.message_count += 1
        self._stream.flush()

    def flush(self) -> None:
        """Close the open chunk and hand it to the OS; a crash after this loses nothing
        written before."""
        if not self.finished:
            self._mcap.flush()

    def finish(self) -> None:
        """Write the summary and indexes and close the file; a second call does nothing."""
        if self.finished:
            return
        self.finished = True
        try:
            self._mcap.finish()
        finally:
            self._stream.close()

    def _channel(self, key: str, kind: PayloadKind) -> _Channel:
        channel = self._channels.get((key, kind))
        if channel is None:
            channel = _Channel(self._register(channel_for(key, kind)))
            self._channels[(key, kind)] = channel
        return channel

    def _register(self, spec: ChannelSpec) -> int:
        schema_id = NO_SCHEMA_ID
        if spec.schema is not None:
            schema_id = self._schema_ids.get(spec.schema, NO_SCHEMA_ID)
            if schema_id == NO_SCHEMA_ID:
                schema_id = self._mcap.register_schema(
                    spec.schema.name, spec.schema.encoding, spec.schema.data
                )
                self._schema_ids[spec.schema] = schema_id
        return self._mcap.register_channel(spec.topic, spec.message_encoding, schema_id)

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()
