"""Reading a recording back, whether it was finished or cut short.

A finished recording ends with a summary, a footer and the closing magic. A recorder killed
before `finish()` leaves a file without them, possibly ending inside a record. `RecordingScan`
reads either kind in one sequential pass (the `mcap` stream reader, chunk CRCs checked) and
stops, without raising, at the first record that is torn or fails its CRC: every complete
chunk before it is read, the rest is reported by offset and reason.
"""

from __future__ import annotations

import enum
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import zstandard
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import FOOTER_SIZE
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC

from services.recorder.capture import SOURCE_METADATA_KEY
from services.recorder.errors import RecordingReadError

# Ways a torn record surfaces from the `mcap` reader's layers: short reads (EndOfFile,
# struct), CRC mismatch and bad UTF-8 (ValueError), a torn zstd frame.
TORN_RECORD_ERRORS = (McapError, ValueError, struct.error, zstandard.ZstdError)


class Completeness(enum.Enum):
    FINISHED = "finished"  # footer and closing magic present: `finish()` ran
    RECOVERED = "recovered"  # no footer: read up to the last complete record


@dataclass(frozen=True, slots=True)
class RecordedChannel:
    id: int
    topic: str
    message_encoding: str
    schema_name: str = ""  # "" when the channel has no schema
    schema_encoding: str = ""
    schema_data: bytes = field(default=b"", repr=False)
    source: str = ""  # the publisher of the channel's samples, "" when unknown


@dataclass(frozen=True, slots=True)
class RecordedMessage:
    channel: RecordedChannel
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    data: bytes = field(repr=False)


def check_mcap(path: Path) -> int:
    """The size of the file at `path` in bytes, if it starts as an MCAP file does."""
    try:
        with path.open("rb") as stream:
            magic = stream.read(len(MCAP0_MAGIC))
            size = stream.seek(0, 2)
    except FileNotFoundError:
        raise RecordingReadError(path, "no such file") from None
    except IsADirectoryError:
        raise RecordingReadError(path, "is a directory, not an MCAP file") from None
    except OSError as error:
        raise RecordingReadError(path, f"cannot read: {error.strerror}") from None
    if magic != MCAP0_MAGIC:
        raise RecordingReadError(
            path, f"not an MCAP file (starts with {magic[:8]!r}, expected {MCAP0_MAGIC!r})"
        )
    return size


def has_footer(path: Path) -> bool:
    """Whether the file ends with a footer record and the closing magic (cheap: reads the
    tail only)."""
    tail_bytes = FOOTER_SIZE + len(MCAP0_MAGIC)
    with path.open("rb") as stream:
        if stream.seek(0, 2) < len(MCAP0_MAGIC) + tail_bytes:
            return False
        stream.seek(-tail_bytes, 2)
        tail = stream.read(tail_bytes)
    return tail[0] == Opcode.FOOTER and tail.endswith(MCAP0_MAGIC)


class RecordingScan:
    """One sequential pass over a recording. Iterate `messages()` once; afterwards
    `channels`, `metadata`, `completeness`, `valid_bytes` and `stop_reason` describe it."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.size_bytes = check_mcap(path)
        self.channels: dict[int, RecordedChannel] = {}
        self.metadata: dict[str, dict[str, str]] = {}
        self._completeness: Completeness | None = None  # known once read to its end
        self.valid_bytes = 0  # the file up to here was read; the rest was torn or missing
        self.stop_reason = ""

    @property
    def completeness(self) -> Completeness:
        if self._completeness is None:
            raise RuntimeError(f"{self.path}: read messages() to the end first")
        return self._completeness

    def messages(self) -> Iterator[RecordedMessage]:
        """Every readable message in file order (sort by `log_time_ns` for replay)."""
        schemas: dict[int, Schema] = {}
        footer_seen = ended = False
        with self.path.open("rb") as stream:
            records = StreamReader(stream, validate_crcs=True).records
            while True:
                try:
                    record = next(records)
                except StopIteration:
                    ended = True
                    break
                except EndOfFile:
                    if stream.tell() > self.valid_bytes:  # else: ends between records
                        self.stop_reason = f"torn record at byte {self.valid_bytes}"
                    break
                except TORN_RECORD_ERRORS as error:
                    self.stop_reason = f"{_describe(error)} at byte {self.valid_bytes}"
                    break
                # A chunk's records come out only once the whole chunk has been read.
                self.valid_bytes = stream.tell()
                match record:
                    case Schema():
                        schemas[record.id] = record
                    case Channel():
                        self.channels[record.id] = _channel(record, schemas.get(record.schema_id))
                    case Message() if record.channel_id not in self.channels:
                        self.stop_reason = f"message on undeclared channel {record.channel_id}"
                        break
                    case Message():
                        yield RecordedMessage(
                            channel=self.channels[record.channel_id],
                            log_time_ns=record.log_time,
                            publish_time_ns=record.publish_time,
                            sequence=record.sequence,
                            data=record.data,
                        )
                    case Metadata():
                        self.metadata[record.name] = dict(record.metadata)
                    case Footer():
                        footer_seen = True
                    case _:
                        pass
        if footer_seen and ended:  # the reader also checked the closing magic
            self._completeness = Completeness.FINISHED
        else:
            self._completeness = Completeness.RECOVERED
            self.stop_reason = self.stop_reason or "file ends after a complete record, no footer"

    def read_all(self) -> list[RecordedMessage]:
        return list(self.messages())


def _channel(record: Channel, schema: Schema | None) -> RecordedChannel:
    source = record.metadata.get(SOURCE_METADATA_KEY, "")
    if schema is None:
        return RecordedChannel(record.id, record.topic, record.message_encoding, source=source)
    return RecordedChannel(
        record.id,
        record.topic,
        record.message_encoding,
        schema_name=schema.name,
        schema_encoding=schema.encoding,
        schema_data=schema.data,
        source=source,
    )


def _describe(error: Exception) -> str:
    detail = str(error)
    return f"torn or corrupt record ({type(error).__name__}{': ' + detail if detail else ''})"
