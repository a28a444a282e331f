"""JSON encoding of wire types, with decoders built once per type and reused."""

from __future__ import annotations

import functools
from typing import Any

import msgspec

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
    """Decode `payload` as `message_type`; raise DecodeError with the reason."""
    try:
        return _decoder(message_type).decode(payload)
    except (msgspec.DecodeError, msgspec.ValidationError) as error:
        raise DecodeError(str(error)) from None
