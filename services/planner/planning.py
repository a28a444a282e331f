"""Planning a goal from a world state with Fast Downward, with typed outcomes.

Rules:
- Goals are resolved to PDDL by `services.world.resolve`; a goal that does not check against the domain and the state's objects is INVALID_GOAL,
  with the reason; one that already holds is GOAL_HOLDS (no planner call).
- Each step of a plan carries the effects it is expected to have, computed by simulating
  the plan from the state, so the executor can tell expected changes from disturbances.
- Identical requests (same state, goal, search and time limit) are answered from an LRU
  cache: planning is a function of its inputs.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass

import msgspec

from schemas.goals import Goal
from schemas.plans import PlanOutcome, PlanStep
from services.pddl import PddlError, Problem, State
from services.pddl.compile import compile_task
from services.pddl.fast_downward import DEFAULT_SEARCH, run_fast_downward
from services.pddl.semantics import effects
from services.world.facts import to_wire
from services.world.resolve import InvalidGoal, resolve_goal

DEFAULT_TIME_LIMIT_S = 30.0


@dataclass(frozen=True)
class PlannerConfig:
    search: tuple[str, ...] = DEFAULT_SEARCH
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    cache_size: int = 128


@dataclass(frozen=True)
class Planned:
    outcome: PlanOutcome
    steps: tuple[PlanStep, ...] = ()
    cost: float = 0.0
    reason: str = ""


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


_LIBRARY_OUTCOMES = {
    "solved": PlanOutcome.SOLVED,
    "unsolvable": PlanOutcome.UNSOLVABLE,
    "timeout": PlanOutcome.TIMEOUT,
    "out_of_memory": PlanOutcome.OUT_OF_MEMORY,
}


class Planner:
    def __init__(self, problem: Problem, config: PlannerConfig = PlannerConfig()) -> None:
        self.problem = problem  # objects and domain; the state comes with each request
        self.config = config
        self._cache: collections.OrderedDict[tuple[object, ...], Planned] = (
            collections.OrderedDict()
        )
        self.planner_calls = 0

    def plan(self, state: State, goal: Goal, time_limit_s: float = 0.0) -> tuple[Planned, bool]:
        """(result, whether it came from the cache)."""
        limit = time_limit_s or self.config.time_limit_s
        key = (state.facts, msgspec.json.encode(goal), self.config.search, limit)
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            return cached, True
        result = self._plan(state, goal, limit)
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
        result = run_fast_downward(task, self.config.search, limit)
        outcome = _LIBRARY_OUTCOMES.get(result.outcome.value, PlanOutcome.ERROR)
        if outcome is not PlanOutcome.SOLVED:
            reason = {
                PlanOutcome.UNSOLVABLE: "Fast Downward proved the goal unreachable",
                PlanOutcome.TIMEOUT: f"no plan within {limit:g} s",
            }.get(
                outcome,
                f"Fast Downward: {result.outcome.value} (exit code {result.exit_code})\n"
                f"{result.output_tail}",
            )
            return Planned(outcome, reason=reason)
        plan = tuple((s.action, s.args) for s in result.steps)
        return Planned(
            PlanOutcome.SOLVED, expected_steps(plan, state, problem), float(result.cost or 0)
        )
