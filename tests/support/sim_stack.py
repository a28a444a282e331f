"""The shipped SAPIEN stack for tests: the same services and scene, the simulation at
`--rate max` with the cameras a test asks for (later arguments win)."""

from __future__ import annotations

from pathlib import Path

from services.supervisor.stack import dump_stack, load_stack, with_arguments

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "deploy" / "stacks" / "sim.toml"


def sim_stack(
    tmp_path: Path, cameras: str = "pantry", rate: str = "max", *, scripted: bool = True
) -> Path:
    """A copy of deploy/stacks/sim.toml whose simulation runs at `rate` and renders
    `cameras` (comma-separated, 'all' or 'none'); without the scripted disturbance if not
    `scripted` (an empty script in `tmp_path`)."""
    extra = ["--rate", rate, "--cameras", cameras]
    if not scripted:
        empty = tmp_path / "no-disturbances.toml"
        empty.write_text("# no scripted disturbance: the test makes its own\n")
        extra += ["--disturbances", str(empty)]
    stack = with_arguments(load_stack(SHIPPED), {"sim": extra})
    path = tmp_path / "sim.toml"
    path.write_text(dump_stack(stack))
    return path
