"""Experiment scenario files: the shipped ones load, and every mistake is refused with
the file, the key and the bad value (services/scenarios/experiment.py); the stack a
scenario derives takes its files everywhere the stack names one
(services/bench/experiment_stack.py); scene variants keep the world valid."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from services.bench.experiment import stack_files
from services.bench.experiment_stack import derive_stack
from services.bench.loop_bench import MOMENTS
from services.bench.scene_variants import placed
from services.runtime.config import ConfigError, dump_toml
from services.scenarios.experiment import load_scenario
from services.supervisor.stack import load_stack

REPO = Path(__file__).resolve().parents[2]
EXPERIMENTS = REPO / "domains/household/experiments"
PAPER = EXPERIMENTS / "fetch-cup.toml"
SCENE = REPO / "domains/household/scenes/fetch-cup.toml"


def write(tmp_path: Path, text: str) -> Path:
    (tmp_path / "stack.toml").write_text((REPO / "deploy/stacks/sim.toml").read_text())
    (tmp_path / "scene.toml").write_text("")
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    return path


GOOD = """\
name = "s"
stack = "stack.toml"
scene = "scene.toml"
[goal]
pddl = "(= (position cup1) dining-table)"
"""


@pytest.mark.parametrize("path", sorted(EXPERIMENTS.glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_scenario_loads_with_its_files(path: Path) -> None:
    scenario = load_scenario(path)
    files = stack_files(scenario)
    assert files.problem.is_file() and files.domain.is_file()
    assert bool(scenario.menu) != bool(scenario.pddl)


def test_the_paper_scenario_gives_the_goal_as_a_menu_path() -> None:
    scenario = load_scenario(PAPER)
    assert scenario.menu == ("drop", "the dining table")
    assert scenario.disturbances == (
        REPO / "domains/household/problems/fetch-cup.disturbances.toml"
    )
    assert scenario.stack == REPO / "deploy/stacks/sim.toml"


def test_the_loop_has_a_scenario_for_each_moment() -> None:
    assert [moment for moment, _ in MOMENTS] == ["approach", "grasp", "carry", "after-drop"]
    assert all(path.is_file() for _, path in MOMENTS)


@pytest.mark.parametrize(
    ("text", "key", "words"),
    [
        (GOOD + "whne = 1\n", "whne", "unknown"),
        (GOOD.replace('name = "s"', 'name = "a b"'), "$.name", "a b"),
        (GOOD.replace('stack = "stack.toml"', 'stack = "nope.toml"'), "$.stack", "nope.toml"),
        (GOOD.replace('scene = "scene.toml"', 'scene = "gone.toml"'), "$.scene", "gone.toml"),
        ('disturbances = "missing.toml"\n' + GOOD, "$.disturbances", "missing.toml"),
        (GOOD.replace("pddl = ", 'menu = ["drop"]\npddl = '), "$.goal", "exactly one"),
        (GOOD.replace('pddl = "(= (position cup1) dining-table)"', 'pddl = "  "'), "$.goal", "menu"),
        (GOOD.replace('pddl = "(= (position cup1) dining-table)"', 'menu = [""]'), "$.goal.menu", ""),
        (GOOD.replace('pddl = "(= (position cup1) dining-table)"', "menu = 3"), "$.goal.menu", "3"),
        (GOOD + "[limits]\nsim_s = -1.0\n", "$.limits.sim_s", "-1"),
        (GOOD.replace('scene = "scene.toml"\n', ""), "scene", "missing"),
    ],
    ids=[
        "unknown-key", "bad-name", "no-stack", "no-scene", "no-script", "both-goals",
        "blank-goal", "empty-label", "menu-not-list", "negative-limit", "scene-missing",
    ],
)  # fmt: skip
def test_a_bad_scenario_is_refused_naming_file_key_and_value(
    tmp_path: Path, text: str, key: str, words: str
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_scenario(path)
    message = str(caught.value)
    assert str(path) in message
    assert key in message
    assert words in message


def test_a_scenario_whose_scene_is_broken_is_refused_before_anything_starts(
    tmp_path: Path,
) -> None:
    path = write(tmp_path, GOOD)
    (tmp_path / "scene.toml").write_text('domain = "nowhere.pddl"\n')
    with pytest.raises(ConfigError, match=r"scene\.toml"):
        stack_files(load_scenario(path))


def test_the_derived_stack_takes_the_scenario_files_everywhere(tmp_path: Path) -> None:
    scenario = load_scenario(EXPERIMENTS / "fetch-two-cups-carry.toml")
    derived = load_stack(derive_stack(scenario.stack, stack_files(scenario, rate="max"), tmp_path))
    commands = {s.name: s.command for s in derived.services}

    def after(service: str, flag: str) -> list[str]:
        command = commands[service]
        return [command[i + 1] for i, part in enumerate(command[:-1]) if part == flag]

    two_cups = str(REPO / "domains/household/problems/fetch-two-cups.pddl")
    for service in ("kb", "goals", "planner", "executor"):
        assert after(service, "--problem") == [two_cups]
    assert after("sim", "--scene") == [str(scenario.scene)]
    assert after("sim", "--disturbances") == [str(scenario.disturbances)]
    assert after("sim", "--rate") == ["max"]
    assert f"problem={two_cups}" in after("recorder", "--input")
    assert f"disturbances={scenario.disturbances}" in after("recorder", "--input")
    assert all(s.ready_timeout_s >= 180 for s in derived.services)  # SAPIEN on a busy machine


def test_an_undisturbed_scenario_runs_with_an_empty_script(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace('scene = "scene.toml"', f'scene = "{SCENE}"'))
    derived = load_stack(
        derive_stack(tmp_path / "stack.toml", stack_files(load_scenario(path)), tmp_path)
    )
    sim = next(s for s in derived.services if s.name == "sim").command
    script = Path(sim[sim.index("--disturbances") + 1])
    assert tomllib.loads(script.read_text()) == {}


def test_a_stack_without_a_place_for_the_scene_is_refused(tmp_path: Path) -> None:
    scenario = load_scenario(PAPER)
    with pytest.raises(ConfigError, match="takes --disturbances, --scene: "):
        derive_stack(REPO / "deploy/stacks/foundation.toml", stack_files(scenario), tmp_path)


def test_a_scene_variant_moves_the_cup_and_stays_a_valid_scene(tmp_path: Path) -> None:
    variant = placed(SCENE, {"cup1": (-3.02, -0.81)}, tmp_path / "variant.toml")
    cup = next(o for o in variant.spec.objects if o.name == "cup1")
    assert tuple(cup.at_m) == (-3.02, -0.81)
    original = tomllib.loads(SCENE.read_text())
    again = tomllib.loads((tmp_path / "variant.toml").read_text())
    assert again["cameras"] == original["cameras"] and again["furniture"] == original["furniture"]
    assert tomllib.loads(dump_toml(original)) == original


def test_a_scene_variant_off_the_shelf_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="at_m"):
        placed(SCENE, {"cup1": (-3.0, 0.0)}, tmp_path / "variant.toml")
