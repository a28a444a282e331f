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

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from services.scenarios.errors import CatalogueError

ANY = "any"
_SCENARIO_KEYS = frozenset({"title", "problem", "optimal_steps", "goals"})
_GOAL_KEYS = frozenset({"action", "arguments"})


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
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as error:
        raise CatalogueError(f"{path}: cannot read the catalogue: {error}") from None
    return {name: _scenario(path, name, table) for name, table in data.items()}


def _scenario(path: Path, name: str, table: object) -> Scenario:
    where = f"{path}: [{name}]"
    if not isinstance(table, dict):
        raise CatalogueError(f"{where}: expected a table, got {table!r}")
    unknown = set(table) - _SCENARIO_KEYS
    if unknown:
        raise CatalogueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    for key in ("title", "problem", "goals"):
        if key not in table:
            raise CatalogueError(f"{where}: missing key {key!r}")
    steps = table.get("optimal_steps")
    if steps is not None and (not isinstance(steps, int) or steps < 0):
        raise CatalogueError(f"{where}: optimal_steps must be an integer >= 0, got {steps!r}")
    goals = table["goals"]
    if not isinstance(goals, list) or not goals:
        raise CatalogueError(f"{where}: goals must be a non-empty array of tables")
    return Scenario(
        name=name,
        title=str(table["title"]),
        problem=path.parent / str(table["problem"]),
        goals=tuple(_goal(f"{where}.goals[{i}]", goal) for i, goal in enumerate(goals)),
        optimal_steps=steps,
    )


def _goal(where: str, table: object) -> TargetGoal:
    if not isinstance(table, dict) or set(table) != _GOAL_KEYS:
        raise CatalogueError(f"{where}: expected a table with keys action and arguments")
    arguments: dict[str, frozenset[str] | None] = {}
    for name, value in table["arguments"].items():
        if value == ANY:
            arguments[name] = None
        elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            arguments[name] = frozenset(value)
        else:
            raise CatalogueError(
                f"{where}.arguments.{name}: expected {ANY!r} or a non-empty list of "
                f"object names, got {value!r}"
            )
    return TargetGoal(action=str(table["action"]), arguments=MappingProxyType(arguments))
