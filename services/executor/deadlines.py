"""How long, in sim time, the executor lets a skill run before it gives up on it.

Rule: every skill gets a budget of sim seconds from its action (`ACTION=SECONDS`, with
`*=SECONDS` for every action not named); its deadline is the sim time at which the
executor dispatched it plus that budget. The robot owns the clock, so a budget counts
`sim/clock` time: a robot that runs slower than real time gets as many steps, and a
stopped robot (whose clock stands still) is caught by its health token instead.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

DEFAULT_BUDGET_S = 30.0
NS_PER_S = 1_000_000_000


class BudgetError(ValueError):
    """A budget entry that is not ACTION=SECONDS with a positive, finite number."""


@dataclass(frozen=True)
class SkillBudgets:
    per_action_s: Mapping[str, float] = field(default_factory=dict)
    default_s: float = DEFAULT_BUDGET_S

    def budget_ns(self, action: str) -> int:
        return round(self.per_action_s.get(action, self.default_s) * NS_PER_S)

    def budget_s(self, action: str) -> float:
        return self.per_action_s.get(action, self.default_s)

    @classmethod
    def parse(cls, entries: Iterable[str]) -> SkillBudgets:
        """From `ACTION=SECONDS` texts; `*=SECONDS` sets the default."""
        per_action: dict[str, float] = {}
        default_s = DEFAULT_BUDGET_S
        for entry in entries:
            action, sep, text = entry.partition("=")
            try:
                seconds = float(text)
            except ValueError:
                seconds = math.nan
            if not sep or not action or not math.isfinite(seconds) or seconds <= 0:
                raise BudgetError(
                    f"expected ACTION=SECONDS (or *=SECONDS) with a positive number, got {entry!r}"
                )
            if action == "*":
                default_s = seconds
            else:
                per_action[action] = seconds
        return cls(per_action, default_s)
