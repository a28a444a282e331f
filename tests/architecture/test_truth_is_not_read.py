"""Ground truth (`sim/truth`) is for tests, benchmarks and re-simulation, and the 3D scene
drawn from it (`sim/tf`, `sim/scene`) for viewers: no decision service (nor the shared
layer they are built from) reads them."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DECIDING = ("kb", "goals", "planner", "executor", "skills", "world", "perception", "pddl")
TRUTH_NAMES = {
    "schemas.sim": frozenset({"SIM_TRUTH", "SimTruth", "ObjectPose"}),
    # Not `SceneUpdate`: perception draws its own detections with it (`perception/scene`);
    # the simulation's scene is reached only through SIM_SCENE or its key.
    "schemas.scene3d": frozenset({"SIM_TF", "SIM_SCENE", "FrameTransforms"}),
}
TRUTH_KEYS = ("sim/truth", "sim/tf", "sim/scene")


def truth_uses(path: Path) -> list[str]:
    uses = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module in TRUTH_NAMES:
            names = TRUTH_NAMES[node.module]
            uses += [f"{path}:{node.lineno}: {a.name}" for a in node.names if a.name in names]
        elif (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and any(key in node.value for key in TRUTH_KEYS)
        ):
            uses.append(f"{path}:{node.lineno}: {node.value!r}")
    return uses


@pytest.mark.parametrize("package", DECIDING)
def test_no_decision_service_reads_the_ground_truth(package: str) -> None:
    folder = REPO / "services" / package
    uses = [u for p in sorted(folder.rglob("*.py")) for u in truth_uses(p)]
    assert uses == []


def test_the_check_sees_a_reader() -> None:
    uses = truth_uses(REPO / "services" / "sim" / "service.py")
    assert any("SIM_TRUTH" in u for u in uses) and any("SIM_TF" in u for u in uses)
