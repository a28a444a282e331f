"""JSON Schema export in the form Foxglove accepts: one self-contained object schema.

msgspec emits `{"$ref": "#/$defs/X", "$defs": {...}}`; Foxglove wants the root object
itself, so the root reference is inlined and the remaining definitions kept under `$defs`
of the root (nested `$ref`s stay valid because they point at `#/$defs/...`).
"""

from __future__ import annotations

from typing import Any

import msgspec


def json_schema(message_type: Any) -> dict[str, Any]:
    """A standalone JSON Schema (draft 2020-12) of `message_type`, root inlined."""
    raw = msgspec.json.schema(message_type)
    defs: dict[str, Any] = dict(raw.pop("$defs", {}))
    root: dict[str, Any] = raw
    ref = root.get("$ref")
    if isinstance(ref, str) and ref.startswith("#/$defs/") and len(root) == 1:
        name = ref.removeprefix("#/$defs/")
        root = dict(defs[name])
        if ref not in msgspec.json.encode(defs).decode():  # not recursive: drop the copy
            del defs[name]
    if "anyOf" in root:  # a tagged union: every alternative is an object
        root = {"type": "object", **root}
    schema: dict[str, Any] = {"$schema": "https://json-schema.org/draft/2020-12/schema", **root}
    if defs:
        schema["$defs"] = defs
    return schema


def schema_name(message_type: Any) -> str:
    """The name under which a type's schema is registered (`refplan.<module>.<Type>`)."""
    name = getattr(message_type, "__name__", None)
    if name is None:  # a union: name it after its members
        name = "|".join(sorted(t.__name__ for t in getattr(message_type, "__args__", ())))
        module = "union"
    else:
        module = message_type.__module__.removeprefix("schemas.")
    return f"refplan.{module}.{name}"
