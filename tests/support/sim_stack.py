"""The shipped SAPIEN stack for tests: the same services and scene, the simulation at
`--rate max` with the cameras a test asks for (later arguments win)."""

from __future__ import annotations

from pathlib import Path

from services.supervisor.stack import dump_stack, load_stack, with_arguments

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "deploy" / "stacks" / "sim.toml"


def sim_stack(
    tmp_path: Path,
    cameras: str = "pantry",
    rate: str = "max",
    *,
    scripted: bool = True,
    script: str = "",
    seen_by: str = "",
) -> Path:
    """A copy of deploy/stacks/sim.toml whose simulation runs at `rate` and renders
    `cameras` (comma-separated, 'all' or 'none'); without the scripted disturbance if not
    `scripted` (an empty script in `tmp_path`), or with `script` (a disturbance script's
    TOML text) in its place; `seen_by` overrides who tells the kb what a disturbance did
    (the shipped stack: the cameras; `report` for a stack that renders none)."""
    extra = ["--rate", rate, "--cameras", cameras]
    if seen_by:
        extra += ["--disturbances-seen-by", seen_by]
    if script:
        path = tmp_path / "disturbances.toml"
        path.write_text(script)
        extra += ["--disturbances", str(path)]
    elif not scripted:
        empty = tmp_path / "no-disturbances.toml"
        empty.write_text("# no scripted disturbance: the test makes its own\n")
        extra += ["--disturbances", str(empty)]
    stack = with_arguments(load_stack(SHIPPED), {"sim": extra})
    path = tmp_path / "sim.toml"
    path.write_text(dump_stack(stack))
    return path
