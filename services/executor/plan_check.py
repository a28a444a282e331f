"""Whether a plan (or one of its steps) still fits the world: the executor's judgement
of a change that is not the running skill's own."""

from __future__ import annotations

from schemas.plans import PlanStep
from services.pddl import PddlError, Problem, State
from services.pddl.semantics import effects, is_applicable
from services.world.resolve import ResolvedGoal


def plan_reaches_goal(
    steps: tuple[PlanStep, ...],
    state: State,
    problem: Problem,
    goal: ResolvedGoal,
    *,
    first_is_running: bool = False,
) -> str | None:
    """None if `steps` run from `state` reach `goal`; else why not. A running first step
    is assumed to complete (its precondition was checked when it was dispatched)."""
    for index, step in enumerate(steps):
        action = problem.domain.actions[step.action]
        try:
            running = first_is_running and index == 0
            if not running and not is_applicable(action, step.args, state, problem):
                return f"step {index + 1} ({step.action} {' '.join(step.args)}) is no longer applicable"
            adds, deletes = effects(action, step.args, state, problem)
        except PddlError as error:
            return f"step {index + 1}: {error}"
        state = state.apply(adds, deletes)
    if not goal.holds_in(state, problem):
        return "the plan no longer ends in the goal"
    return None


def step_applicable(step: PlanStep, state: State, problem: Problem) -> bool:
    """Whether `step`'s precondition holds in `state` (False if it cannot be judged)."""
    action = problem.domain.actions[step.action]
    try:
        return is_applicable(action, step.args, state, problem)
    except PddlError:
        return False
