"""A scene file with its objects placed elsewhere on the furniture they start on.

For the experiment loop: the same world, the cups at other spots of their shelves. The
variant is the scene file's own content with `at_m` of the named objects replaced and its
`domain`/`problem` made absolute (the variant lives in another folder), written as TOML
and read back through `load_scene`, which checks that each spot lies on its furniture.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from services.runtime.config import dump_toml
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
