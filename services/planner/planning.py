"""Planning a goal from a world state with Fast Downward, with typed outcomes.

Rules:
- Goals are resolved to PDDL by `services.world.resolve`; a goal that does not check
  against the domain and the state's objects is INVALID_GOAL, with the reason; one that already holds is GOAL_HOLDS (no planner call).
- Each step of a plan carries the effects it is expected to have, computed by simulating
  the plan from the state, so the executor can tell expected changes from disturbances.
- A request's time limit is 0 (the configured default) or seconds in
  ``(0, max_time_limit_s]``; anything else is refused with :class:`InvalidLimit`. Fast
  Downward runs under that CPU-time limit and the configured memory cap, in a process
  group of its own that :meth:`Planner.stop` ends (see `services.pddl.fast_downward`).
- Identical requests (same state, goal, search and time limit) are answered from an LRU
  cache when their outcome is decided by the request alone (:func:`is_decided`):
  planning is a function of its inputs, running out of time or memory is not.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from typing import assert_never

import msgspec

from schemas.goals import Goal
from schemas.plans import PlanOutcome, PlanStep
from services.pddl import PddlError, Problem, State
from services.pddl.compile import compile_task
from services.pddl.fast_downward import (
    DEFAULT_MEMORY_LIMIT_MB,
    DEFAULT_SEARCH,
    FastDownward,
    LimitError,
    check_limits,
)
from services.pddl.semantics import effects
from services.world.facts import to_wire
from services.world.resolve import InvalidGoal, resolve_goal

DEFAULT_TIME_LIMIT_S = 30.0
DEFAULT_MAX_TIME_LIMIT_S = 300.0


@dataclass(frozen=True)
class PlannerConfig:
    """``time_limit_s`` is the default CPU-time limit of a plan, ``max_time_limit_s`` the
    most a request may ask for, ``memory_limit_mb`` the address-space cap of each Fast
    Downward process; all are checked against the runner's bounds on construction."""

    search: tuple[str, ...] = DEFAULT_SEARCH
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    max_time_limit_s: float = DEFAULT_MAX_TIME_LIMIT_S
    memory_limit_mb: int = DEFAULT_MEMORY_LIMIT_MB
    cache_size: int = 128

    def __post_init__(self) -> None:
        check_limits(self.max_time_limit_s, self.memory_limit_mb)
        check_limits(self.time_limit_s, self.memory_limit_mb)
        if self.time_limit_s > self.max_time_limit_s:
            raise LimitError(
                f"default time limit {self.time_limit_s:g} s is above the most a request "
                f"may ask for, {self.max_time_limit_s:g} s"
            )
        if self.cache_size < 0:
            raise ValueError(f"cache_size must be >= 0, got {self.cache_size}")


@dataclass(frozen=True)
class Planned:
    """``reason`` is one line, for people; ``diagnostic`` the planner's last lines of
    output when it failed, for the log."""

    outcome: PlanOutcome
    steps: tuple[PlanStep, ...] = ()
    cost: float = 0.0
    reason: str = ""
    diagnostic: str = ""


def last_line(output: str) -> str:
    """The last non-blank line of ``output``, stripped."""
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def expected_steps(
    plan: tuple[tuple[str, tuple[str, ...]], ...], state: State, problem: Problem
) -> tuple[PlanStep, ...]:
    """Each step with the adds and deletes it has when the plan runs from `state`."""
    steps = []
    for name, args in plan:
        adds, deletes = effects(problem.domain.actions[name], args, state, problem)
        steps.append(PlanStep(action=name, args=args, adds=to_wire(adds), deletes=to_wire(deletes)))
        state = state.apply(adds, deletes)
    return tuple(steps)


class PlannerError(Exception):
    """Root of the planner's refusals; the message names the bad value."""


class InvalidLimit(PlannerError):
    """A requested limit that is not a number in the planner's allowed range."""


def requested_time_limit(requested_s: float, config: PlannerConfig) -> float:
    """The CPU-time limit for a request: 0 means the configured default; anything else
    must be a number of seconds in ``(0, config.max_time_limit_s]`` (NaN, infinities and
    negatives refused)."""
    if requested_s == 0:
        return config.time_limit_s
    if not (math.isfinite(requested_s) and 0 < requested_s <= config.max_time_limit_s):
        raise InvalidLimit(
            f"time_limit_s={requested_s!r} is out of range: give 0 (the planner's default, "
            f"{config.time_limit_s:g} s) or seconds in (0, {config.max_time_limit_s:g}]"
        )
    return requested_s


def is_decided(outcome: PlanOutcome) -> bool:
    """Whether an outcome is a function of the request alone (so it may be cached):
    running out of time or memory, or failing, depends on the machine and may not recur."""
    match outcome:
        case (
            PlanOutcome.SOLVED
            | PlanOutcome.GOAL_HOLDS
            | PlanOutcome.UNSOLVABLE
            | PlanOutcome.SEARCH_INCOMPLETE
            | PlanOutcome.INVALID_GOAL
        ):
            return True
        case PlanOutcome.TIMEOUT | PlanOutcome.OUT_OF_MEMORY | PlanOutcome.ERROR:
            return False
        case unreachable:
            assert_never(unreachable)


class Planner:
    def __init__(self, problem: Problem, config: PlannerConfig = PlannerConfig()) -> None:
        self.problem = problem  # objects and domain; the state comes with each request
        self.config = config
        self.fast_downward = FastDownward()
        self._cache: collections.OrderedDict[tuple[object, ...], Planned] = (
            collections.OrderedDict()
        )
        self.planner_calls = 0

    def stop(self) -> None:
        """End the Fast Downward run going on, if any; later plans fail with ERROR."""
        self.fast_downward.stop()

    def plan(self, state: State, goal: Goal, time_limit_s: float = 0.0) -> tuple[Planned, bool]:
        """(result, whether it came from the cache). Raises :class:`InvalidLimit` for a
        time limit outside the allowed range (see :func:`requested_time_limit`)."""
        limit = requested_time_limit(time_limit_s, self.config)
        key = (state.facts, msgspec.json.encode(goal), self.config.search, limit)
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            return cached, True
        result = self._plan(state, goal, limit)
        if is_decided(result.outcome):
            self._cache[key] = result
            if len(self._cache) > self.config.cache_size:
                self._cache.popitem(last=False)
        return result, False

    def _plan(self, state: State, goal: Goal, limit: float) -> Planned:
        problem = self.problem.with_init(state)
        try:
            resolved = resolve_goal(goal, problem)
        except InvalidGoal as error:
            return Planned(PlanOutcome.INVALID_GOAL, reason=str(error))
        if resolved.holds_in(state, problem):
            return Planned(PlanOutcome.GOAL_HOLDS, reason="the goal holds already")
        try:
            task = compile_task(
                problem.domain,
                problem,
                resolved.condition,
                resolved.extra_facts,
                resolved.extra_predicates,
            )
        except PddlError as error:
            return Planned(PlanOutcome.INVALID_GOAL, reason=str(error))
        self.planner_calls += 1
        result = self.fast_downward.run(
            task, self.config.search, limit, self.config.memory_limit_mb
        )
        if result.outcome is not PlanOutcome.SOLVED:
            reason = (
                f"Fast Downward: {result.reason} (caps: {limit:g} CPU seconds, "
                f"{self.config.memory_limit_mb} MiB)"
            )
            last = last_line(result.output_tail) if result.outcome is PlanOutcome.ERROR else ""
            if last:
                reason += f"; its last output: {last}"
            return Planned(result.outcome, reason=reason, diagnostic=result.output_tail)
        plan = tuple((s.action, s.args) for s in result.steps)
        return Planned(
            PlanOutcome.SOLVED, expected_steps(plan, state, problem), float(result.cost or 0)
        )
