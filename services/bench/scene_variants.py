"""A scene file with its objects placed elsewhere on the furniture they start on.

For the experiment loop: the same world, the cups at other spots of their shelves. The
variant is the scene file's own content with `at_m` of the named objects replaced and its
`domain`/`problem` made absolute (the variant lives in another folder), written as TOML
and read back through `load_scene`, which checks that each spot lies on its furniture.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import msgspec

from services.world.scene import Scene, load_scene


def placed(scene_path: Path, spots: dict[str, tuple[float, float]], out: Path) -> Scene:
    """Write the scene at `scene_path` with object `name` at `spots[name]` (world x, y)
    to `out`; the variant as loaded (ConfigError if a spot is off its furniture)."""
    with scene_path.open("rb") as stream:
        document = tomllib.load(stream)
    for key in ("domain", "problem"):
        document[key] = str((scene_path.parent / document[key]).resolve())
    unknown = set(spots) - {o["name"] for o in document.get("objects", [])}
    if unknown:
        raise ValueError(f"{scene_path} has no object {', '.join(sorted(unknown))}")
    for obj in document.get("objects", []):
        if obj["name"] in spots:
            obj["at_m"] = list(spots[obj["name"]])
    out.write_text(f"# {scene_path.name} with objects placed elsewhere\n" + dump_toml(document))
    return load_scene(out)


def dump_toml(document: dict[str, Any]) -> str:
    """TOML text of a document of scalars, tables and arrays of tables (nested tables
    inline), as `tomllib` reads back to the same document."""
    lines: list[str] = []
    tables: list[str] = []
    for key, value in document.items():
        if isinstance(value, dict):
            tables += ["", f"[{key}]", *(f"{k} = {_value(v)}" for k, v in value.items())]
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for entry in value:
                tables += ["", f"[[{key}]]", *(f"{k} = {_value(v)}" for k, v in entry.items())]
        else:
            lines.append(f"{key} = {_value(value)}")
    return "\n".join(lines + tables) + "\n"


def _value(value: Any) -> str:
    match value:
        case bool():
            return "true" if value else "false"
        case int() | float():
            return repr(value)
        case str():
            return msgspec.json.encode(value).decode()  # a JSON string is a TOML basic string
        case list():
            return "[" + ", ".join(_value(v) for v in value) + "]"
        case dict():
            return "{ " + ", ".join(f"{k} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"no TOML form for {value!r}")
