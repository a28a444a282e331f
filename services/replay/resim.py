"""Re-simulation of a recorded SAPIEN run (`refplan replay FILE --resim`).

Everything comes from the recording: the scene, domain and problem from its metadata (the
recorder's `--input scene=...`, `domain=...`, `problem=...`), the simulation's inputs
from `sim/input` and the ground truth to compare from `sim/truth` (every part of the run,
a restarted recorder's duplicates dropped). `files` replaces recorded inputs by name, to
re-simulate a recording made before it carried its scene. The comparison itself is the
simulation's (`services.sim.resim`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import msgspec

from schemas.sim import SIM_INPUT, SIM_TRUTH, SimInput, SimTruth
from services.pddl import PddlError, parse_domain, parse_problem
from services.replay.errors import ReplayError
from services.replay.inputs import recorded_names, require, run_files
from services.replay.run import read_run
from services.runtime.config import ConfigError
from services.world.scene import parse_scene

if TYPE_CHECKING:
    from services.sim.resim import ResimResult

NEEDS = ("scene", "domain", "problem")


def resim_recording(recording: Path, files: Mapping[str, str] | None = None) -> ResimResult:
    """The `ResimResult` of re-simulating the run `recording` belongs to; ReplayError
    with one line if it cannot be re-simulated (no scene, no inputs, a bad file)."""
    run = read_run(recording)
    inputs = run_files(run.metadata, recording)
    inputs.update(files or {})
    require(inputs, NEEDS, "re-simulation", recording)
    names = recorded_names(run.metadata)
    recorded_inputs: list[SimInput] = []
    recorded_truth: list[SimTruth] = []
    for message in run.messages:
        path = message.channel.topic.split("/", 2)[-1]
        try:
            if path == SIM_INPUT.path:
                recorded_inputs.append(msgspec.json.decode(message.data, type=SimInput))
            elif path == SIM_TRUTH.path:
                recorded_truth.append(msgspec.json.decode(message.data, type=SimTruth))
        except msgspec.DecodeError as error:
            raise ReplayError(f"{recording}: a recorded {path} message: {error}") from None
    if not recorded_truth:
        raise ReplayError(
            f"{recording}: no {SIM_TRUTH.path} messages: not a run of the simulation, or "
            "recorded before it published its ground truth"
        )
    try:
        domain = parse_domain(inputs["domain"], names.get("domain", "<recorded domain>"))
        problem = parse_problem(
            inputs["problem"], domain, names.get("problem", "<recorded problem>")
        )
        scene = parse_scene(inputs["scene"], names.get("scene", "<recorded scene>"), problem)
    except (PddlError, ConfigError) as error:
        raise ReplayError(f"{recording}: {error}") from None
    from services.sim.resim import resimulate  # SAPIEN: only when re-simulating

    return resimulate(scene, recorded_inputs, recorded_truth)
