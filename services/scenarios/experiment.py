"""Experiment scenarios: one TOML file says what a run of the whole system is.

    name = "fetch-cup"
    stack = "../../../deploy/stacks/sim.toml"       # which services run
    scene = "../scenes/fetch-cup.toml"              # the world (it names domain and problem)
    disturbances = "../problems/fetch-cup.disturbances.toml"   # optional
    [goal]
    menu = ["drop", "the dining table"]             # entry labels, from the root menu ...
    # pddl = "(= (position cup1) dining-table)"     # ... or the goal in PDDL (one of them)
    [limits]
    sim_s = 300.0                                    # the goal must end within this

Paths are relative to the scenario file. The format is documented in
docs/experiments.md. Rule: the file is a config, so unknown keys, a goal that is both or
neither a menu path and PDDL, an empty menu path and files that do not exist are each
refused with the file, the key and the bad value. What the named files say (a valid
scene, script, stack) is checked by whoever reads them (`refplan run` checks all before
it starts anything).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import msgspec

from services.runtime.config import ConfigError, load_toml

DEFAULT_SIM_S = 600.0


class _Strict(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    pass


class GoalTable(_Strict, frozen=True):
    menu: list[Annotated[str, msgspec.Meta(min_length=1)]] = []
    pddl: str = ""


class LimitsTable(_Strict, frozen=True):
    sim_s: Annotated[float, msgspec.Meta(gt=0)] = DEFAULT_SIM_S


class ScenarioFile(_Strict, frozen=True):
    name: Annotated[str, msgspec.Meta(pattern=r"^[A-Za-z0-9][A-Za-z0-9_-]*$")]
    stack: str
    scene: str
    goal: GoalTable
    disturbances: str = ""
    description: str = ""
    limits: LimitsTable = LimitsTable()


@dataclass(frozen=True)
class Scenario:
    """A scenario with its paths resolved. `menu` (entry labels, in order) or `pddl` is
    the goal; `disturbances` is None for a run nobody disturbs."""

    path: Path
    name: str
    stack: Path
    scene: Path
    disturbances: Path | None
    menu: tuple[str, ...]
    pddl: str
    sim_s: float
    description: str = ""


def load_scenario(path: Path) -> Scenario:
    """The scenario in `path`; ConfigError naming the file, the key and the value."""
    spec = load_toml(path, ScenarioFile)
    goal = spec.goal
    if bool(goal.menu) == bool(goal.pddl.strip()):
        found = f"menu = {goal.menu!r}, pddl = {goal.pddl!r}"
        raise ConfigError(
            str(path),
            f"`$.goal` must give exactly one of `menu` (entry labels) or `pddl`, got {found}",
            "$.goal",
        )
    folder = path.parent

    def existing(key: str, value: str) -> Path:
        resolved = (folder / value).resolve()
        if not resolved.is_file():
            raise ConfigError(
                str(path), f"`$.{key}` = {value!r}: no such file ({resolved})", f"$.{key}"
            )
        return resolved

    return Scenario(
        path=path.resolve(),
        name=spec.name,
        stack=existing("stack", spec.stack),
        scene=existing("scene", spec.scene),
        disturbances=existing("disturbances", spec.disturbances) if spec.disturbances else None,
        menu=tuple(goal.menu),
        pddl=goal.pddl.strip(),
        sim_s=spec.limits.sim_s,
        description=spec.description,
    )
