"""Fixed scenarios with target goals, read from a ``scenarios.toml`` catalogue.

Format (one table per scenario, keyed by its name)::

    [s2-drink-beer]
    title = "Drink beer using a beer mug"
    problem = "s2-drink-beer.pddl"      # relative to the catalogue's folder
    optimal_steps = 4                   # optional: menu steps of an optimal user

    [[s2-drink-beer.goals]]             # one or more, reached in this order
    action = "drink"
    arguments = { r = ["omnirob"], h = ["me"], c = ["beer"], v = ["glass3", "glass4"] }

``arguments`` names every parameter of the action (without ``?``). Its value is the list
of objects the task accepts for that parameter, or the string ``"any"`` when the task
does not care (a parameter that only says where the action happens). A step is a
refinement or a ``back`` in the goal menu; ``optimal_steps`` counts the steps of all
goals of the scenario together.

Rules: unknown keys are rejected, an empty object list is rejected, and every error
names the file, the scenario and the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Literal

import msgspec

from services.runtime.config import ConfigError, load_toml
from services.scenarios.errors import CatalogueError

ANY = "any"

ObjectNames = Annotated[list[str], msgspec.Meta(min_length=1)]


class _GoalTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    action: str
    arguments: dict[str, Literal["any"] | ObjectNames]


class _ScenarioTable(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    title: str
    problem: str
    goals: Annotated[list[_GoalTable], msgspec.Meta(min_length=1)]
    optimal_steps: Annotated[int, msgspec.Meta(ge=0)] | None = None


@dataclass(frozen=True, slots=True)
class TargetGoal:
    """An action and, per parameter name, the accepted objects (None: any object)."""

    action: str
    arguments: Mapping[str, frozenset[str] | None]

    def accepts(self, action: str, binding: Mapping[str, str]) -> bool:
        """True if ``action`` with ``binding`` (parameter -> object) is this goal."""
        if action != self.action or set(binding) != set(self.arguments):
            return False
        return all(
            allowed is None or binding[name] in allowed for name, allowed in self.arguments.items()
        )


@dataclass(frozen=True, slots=True)
class Scenario:
    name: str
    title: str
    problem: Path
    goals: tuple[TargetGoal, ...]
    optimal_steps: int | None


def load_catalogue(path: str | Path) -> dict[str, Scenario]:
    """Every scenario of the catalogue at ``path``, in file order."""
    path = Path(path)
    try:
        tables = load_toml(path, dict[str, _ScenarioTable])
    except ConfigError as error:
        raise CatalogueError(str(error)) from None
    return {
        name: Scenario(
            name=name,
            title=table.title,
            problem=path.parent / table.problem,
            goals=tuple(_goal(goal) for goal in table.goals),
            optimal_steps=table.optimal_steps,
        )
        for name, table in tables.items()
    }


def _goal(table: _GoalTable) -> TargetGoal:
    arguments = {
        name: None if value == ANY else frozenset(value) for name, value in table.arguments.items()
    }
    return TargetGoal(action=table.action, arguments=MappingProxyType(arguments))
