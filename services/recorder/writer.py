"""The run's MCAP file: every payload appended as it came, on lazily registered channels.

Rules:
- Chunked and zstd-compressed with *small* chunks (`DEFAULT_CHUNK_SIZE_BYTES`): the `mcap`
  writer holds the open chunk in memory, so a process killed with SIGKILL loses that chunk
  and nothing before it. `flush()` closes the open chunk early (the service calls it on a
  timer, so a quiet system loses at most the last interval); after every message the file
  object is flushed, so whatever the `mcap` writer has emitted is in the OS, not in Python.
- Channels are registered on first use, one per (key, payload kind, publisher)
  (`channels`); a sample's publisher (`capture.Origin`) is the channel's metadata
  `SOURCE_METADATA_KEY` ("" when unknown). Schemas once per distinct schema, shared by the
  channels that use it.
- `log_time` is the payload's sim stamp (`payload.Stamper`), never the wall clock; MCAP
  allows any order and readers sort (ties replay in write order). `publish_time` is the
  publisher's Zenoh timestamp (`capture.Origin.published_ns`, a hybrid logical clock: the
  order of publication across publishers) when the sample carries one, else the log time;
  it orders, nothing decides from it.
  `sequence` is the publisher's own number of the sample when it is known (so the same
  sample recorded in two part files is recognised), else counts the channel's messages
  from 0.
- Metadata records are written first, outside chunks, so they survive a crash.
- `finish()` writes the summary and indexes; a file without them is still readable by
  `recovery`.
- `create` leaves no file behind when it cannot write the file's start (a full disk): a
  recording either begins with its header and metadata or does not exist.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer

from services.recorder.capture import SOURCE_METADATA_KEY, Origin
from services.recorder.channels import ChannelSpec, SchemaSpec, channel_for
from services.recorder.errors import RecorderError
from services.recorder.payload import PayloadKind, Stamper, inspect_payload
from services.recorder.provenance import PROJECT_DISTRIBUTION, installed_version

DEFAULT_CHUNK_SIZE_BYTES = 64 * 1024
NO_SCHEMA_ID = 0  # MCAP: a channel with schema id 0 has no schema
MCAP_PROFILE = ""  # no MCAP profile: json channels with jsonschema schemas
LIBRARY = f"refplan-recorder/{installed_version(PROJECT_DISTRIBUTION)}"
MCAP_SEQUENCE_MODULO = 2**32  # MCAP sequence numbers are unsigned 32-bit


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
        last_stamp_ns: int = 0,
    ) -> None:
        if chunk_size_bytes <= 0:
            raise RecorderError(f"chunk size must be > 0 bytes, got {chunk_size_bytes}")
        self._stream = stream
        self._mcap = Writer(stream, chunk_size=chunk_size_bytes, compression=CompressionType.ZSTD)
        self._mcap.start(profile=MCAP_PROFILE, library=LIBRARY)
        for name, record in metadata.items():
            self._mcap.add_metadata(name, dict(record))
        self._stream.flush()
        self._channels: dict[tuple[str, PayloadKind, str], _Channel] = {}
        self._schema_ids: dict[SchemaSpec, int] = {}
        self._stamper = Stamper(last_stamp_ns)
        self.message_count = 0
        self.finished = False

    @classmethod
    def create(
        cls,
        path: Path,
        *,
        metadata: Mapping[str, Mapping[str, str]],
        chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
        last_stamp_ns: int = 0,
    ) -> RunWriter:
        """A writer on a new file at `path` (parent folders made); never overwrites.
        `last_stamp_ns` stamps unstamped messages until the first stamped one (a later part
        of a run starts where the earlier left off)."""
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            stream = path.open("xb")
        except FileExistsError:
            raise RecorderError(f"{path}: a recording of that name exists already") from None
        except OSError as error:
            raise RecorderError(f"{path}: cannot create: {error.strerror}") from None
        try:
            return cls(
                stream,
                metadata=metadata,
                chunk_size_bytes=chunk_size_bytes,
                last_stamp_ns=last_stamp_ns,
            )
        except OSError as error:
            with contextlib.suppress(OSError):
                stream.close()
            with contextlib.suppress(OSError):
                path.unlink()
            raise RecorderError(f"{path}: cannot start: {error.strerror or error}") from None

    @property
    def last_stamp_ns(self) -> int:
        return self._stamper.last_stamp_ns

    def abandon(self) -> None:
        """Give the file up after a failed write: close it without a summary (what reached
        the disk stays readable by `recovery`); later writes are refused."""
        self.finished = True
        with contextlib.suppress(OSError, ValueError):
            self._stream.close()

    def write(self, key: str, payload: bytes, origin: Origin | None = None) -> None:
        """Append one payload received on concrete `key` from `origin` (if known)."""
        if self.finished:
            raise RecorderError(f"write on {key!r} after the recording was finished")
        info = inspect_payload(payload)
        log_time_ns = self._stamper.log_time_ns(info)
        channel = self._channel(key, info.kind, origin.source if origin else "")
        sequence = channel.next_sequence
        if origin is not None:
            sequence = origin.sequence % MCAP_SEQUENCE_MODULO
        self._mcap.add_message(
            channel_id=channel.id,
            log_time=log_time_ns,
            data=payload,
            publish_time=origin.published_ns if origin and origin.published_ns else log_time_ns,
            sequence=sequence,
        )
        channel.next_sequence += 1
        self.message_count += 1
        self._stream.flush()

    def flush(self) -> None:
        """Close the open chunk and hand it to the OS; a crash after this loses nothing
        written before."""
        if not self.finished:
            self._mcap.flush()  # type: ignore[no-untyped-call]  # mcap leaves it untyped

    def finish(self) -> None:
        """Write the summary and indexes and close the file; a second call does nothing."""
        if self.finished:
            return
        self.finished = True
        try:
            self._mcap.finish()  # type: ignore[no-untyped-call]  # mcap leaves it untyped
        finally:
            self._stream.close()

    def _channel(self, key: str, kind: PayloadKind, source: str) -> _Channel:
        channel = self._channels.get((key, kind, source))
        if channel is None:
            channel = _Channel(self._register(channel_for(key, kind), source))
            self._channels[(key, kind, source)] = channel
        return channel

    def _register(self, spec: ChannelSpec, source: str) -> int:
        schema_id = NO_SCHEMA_ID
        if spec.schema is not None:
            schema_id = self._schema_ids.get(spec.schema, NO_SCHEMA_ID)
            if schema_id == NO_SCHEMA_ID:
                schema_id = self._mcap.register_schema(
                    spec.schema.name, spec.schema.encoding, spec.schema.data
                )
                self._schema_ids[spec.schema] = schema_id
        metadata = {SOURCE_METADATA_KEY: source} if source else {}
        return self._mcap.register_channel(
            spec.topic, spec.message_encoding, schema_id, metadata=metadata
        )

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()
