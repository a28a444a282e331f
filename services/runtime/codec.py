"""JSON encoding of wire types, with decoders built once per type and reused."""

from __future__ import annotations

import functools
from typing import Any

import msgspec

from schemas import legacy

_encoder = msgspec.json.Encoder()


class DecodeError(ValueError):
    """A payload that is not a valid message of the expected type; the text says why
    (msgspec's path, e.g. "Expected `int`, got `str` - at `$.step`")."""


def encode(message: Any) -> bytes:
    return _encoder.encode(message)


@functools.cache
def _decoder(message_type: Any) -> msgspec.json.Decoder[Any]:
    return msgspec.json.Decoder(message_type)


def decode(payload: bytes, message_type: Any) -> Any:
    """Decode `payload` as `message_type`; raise DecodeError with the reason (nesting
    too deep for the interpreter's stack included: garbage never raises anything else)."""
    decoder = _decoder(message_type)
    try:
        return decoder.decode(payload)
    except msgspec.ValidationError as error:
        # Perhaps a first published form of a type that changed since: upgrade, retry once.
        try:
            raw = msgspec.json.decode(payload)
            if legacy.upgrade(raw):
                return decoder.decode(_encoder.encode(raw))
        except (msgspec.DecodeError, msgspec.ValidationError, RecursionError):
            pass
        raise DecodeError(str(error)) from None
    except msgspec.DecodeError as error:
        raise DecodeError(str(error)) from None
    except RecursionError:
        # msgspec recurses once per nesting level of untyped (Any) values.
        raise DecodeError(f"nested too deep ({len(payload):,} bytes)") from None


def decode_any(payload: bytes) -> Any:
    """Decode JSON of any shape; DecodeError if it is not JSON or nested too deep."""
    return decode(payload, Any)


def convert(value: Any, message_type: Any) -> Any:
    """`value` (decoded JSON, e.g. an `Exchange.request`) as `message_type`, old forms
    upgraded like `decode` does; raise DecodeError with the reason."""
    try:
        return msgspec.convert(value, message_type)
    except msgspec.ValidationError as error:
        try:
            copy = msgspec.json.decode(_encoder.encode(value))
            if legacy.upgrade(copy):
                return msgspec.convert(copy, message_type)
        except (msgspec.DecodeError, msgspec.ValidationError, RecursionError):
            pass
        raise DecodeError(str(error)) from None
