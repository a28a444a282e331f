"""The shipped SAPIEN stack for tests: the same services and scene, the simulation at
`--rate max` with the cameras a test asks for."""

from __future__ import annotations

import tomllib
from pathlib import Path

from tests.support.closed_loop import _toml_value

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "deploy" / "stacks" / "sim.toml"


def sim_stack(tmp_path: Path, cameras: str = "pantry", rate: str = "max") -> Path:
    """A copy of deploy/stacks/sim.toml whose simulation runs at `rate` and renders
    `cameras` (comma-separated, 'all' or 'none')."""
    stack = tomllib.loads(SHIPPED.read_text())
    lines = [f"name = {_toml_value(stack['name'])}"]
    for service in stack["services"]:
        command = list(service["command"])
        if service["name"] == "sim":
            command[command.index("--rate") + 1] = rate
            command += ["--cameras", cameras]
        lines.append("\n[[services]]")
        lines += [
            f"{key} = {_toml_value(value)}"
            for key, value in {**service, "command": command}.items()
        ]
    path = tmp_path / "sim.toml"
    path.write_text("\n".join(lines) + "\n")
    return path
