"""Menus offer only what Fast Downward can plan, and never what it cannot.

*Offered => plannable*: in each small generated world (and one rearranged by
``disturbed_state``), every entry of every action's first argument menu, completed with
``any`` for the parameters after it, is a goal Fast Downward solves, and so is the goal at
the bottom of a random walk through each action's menus. Each plan is replayed to check
that it really reaches its goal.

*Unplannable => not offered*: worlds are made to hold unreachable goals (things lost at
``nowhere``; no beer anywhere); no menu offers them, and Fast Downward confirms that such
a goal, had it been offered, has no plan.
"""

from __future__ import annotations

import random

import pytest

from services.goals import EntryKind
from services.pddl import PlanOutcome, run_fast_downward
from services.pddl.semantics import holds, successor
from services.world.goal_condition import compile_goal
from tests.properties.worlds import (
    DISTURBED_PLAN_WORLDS,
    PLAN_WORLDS,
    SEARCH,
    disturbed_state,
    session,
    world,
)

pytestmark = pytest.mark.integration
REFINING = (EntryKind.REFINE, EntryKind.OTHER)


def complete_with_any(menu):
    while not menu.is_complete:
        menu.any()
    return menu.goal()


def assert_plannable(problem, goal, what: str) -> None:
    """Fast Downward solves ``goal`` from the problem's initial state, and replaying the
    plan there really reaches it."""
    result = run_fast_downward(goal.task(problem), search=SEARCH, time_limit_s=30)
    assert result.outcome is PlanOutcome.SOLVED, f"{what}: {result.outcome} for {goal.pddl}"
    state = problem.init
    for step in result.steps:
        state = successor(problem.domain.actions[step.action], step.args, state, problem)
    extended = state.with_facts(goal.compiled.facts)
    assert holds(goal.compiled.condition, extended, problem), f"{what}: plan misses the goal"


def check_first_entries(problem) -> None:
    """Every entry of every action's first argument menu leads to a plannable goal."""
    for action in session(problem).actions():
        probe = session(problem)
        probe.choose(action)
        if probe.is_complete:
            assert_plannable(problem, probe.goal(), f"{action} (settled without asking)")
            continue
        for entry in probe.menu.entries:
            if entry.kind not in REFINING:
                continue
            menu = session(problem)
            menu.choose(action)
            menu.choose(entry.index)
            assert_plannable(problem, complete_with_any(menu), f"{action} / {entry.formula}")


@pytest.mark.parametrize(("objects", "seed"), PLAN_WORLDS)
def test_every_first_entry_leads_to_a_plannable_goal(objects, seed):
    check_first_entries(world(objects, seed))


@pytest.mark.parametrize(("objects", "seed"), PLAN_WORLDS[-1:])
def test_random_walks_to_the_bottom_end_in_plannable_goals(objects, seed):
    """Entries deeper down: each action refined by random entries until it is complete."""
    problem = world(objects, seed)
    rng = random.Random(seed)
    for action in session(problem).actions():
        menu = session(problem)
        menu.choose(action)
        path = [action]
        while not menu.is_complete:
            entry = rng.choice([e for e in menu.menu.entries if e.kind in REFINING])
            path.append(entry.formula)
            menu.choose(entry.index)
        assert_plannable(problem, menu.goal(), " / ".join(path))


@pytest.mark.parametrize(("objects", "seed"), DISTURBED_PLAN_WORLDS)
def test_every_first_entry_is_plannable_in_a_rearranged_world(objects, seed):
    problem = world(objects, seed)
    check_first_entries(problem.with_init(disturbed_state(problem, random.Random(seed))))


def _with_lost_things_and_no_beer(objects: int, seed: int):
    """A generated world where the first cup and the first glass are lost (`nowhere`)
    and every vessel with beer is empty instead."""
    problem = world(objects, seed)
    state = problem.init
    lost = [o for o in ("cup1", "glass1") if o in problem.objects]
    for obj in lost:
        state = state.set_value("position", (obj,), "nowhere")
    for fact in list(state.facts_of("contains")):
        if fact.args[1] == "beer":
            state = state.set_value("contains", fact.args[:1], "empty")
    return problem.with_init(state), lost


@pytest.mark.parametrize(("objects", "seed"), PLAN_WORLDS)
def test_unreachable_goals_are_never_offered(objects, seed):
    problem, lost = _with_lost_things_and_no_beer(objects, seed)
    assert lost
    for action in ("grasp", "drop", "give"):
        menu = session(problem)
        menu.choose(action)
        transportable = next(a for a in menu.arguments if a.parameter == "?t")
        offered = set(transportable.candidates.names())
        assert offered and not offered & set(lost), (action, sorted(offered & set(lost)))
    for action, parameter in (("drink", "?c"), ("pour", "?l")):
        menu = session(problem)
        menu.choose(action)
        while not menu.is_complete and menu.frame.current.parameter != parameter:
            menu.any()
        drinks = next(a for a in menu.arguments if a.parameter == parameter)
        assert "beer" not in drinks.candidates.names(), action

    # What was left out is really unplannable, so the check above is not vacuous.
    domain = problem.domain
    drop_lost = compile_goal(
        problem, domain.actions["drop"], [["omnirob"], [lost[0]], ["dining-table"]]
    )
    drink_beer = compile_goal(
        problem,
        domain.actions["drink"],
        [["omnirob"], ["me"], ["beer"], sorted(problem.objects_of_type("vessel"))],
    )
    for goal in (drop_lost, drink_beer):
        result = run_fast_downward(goal.task(problem), search=SEARCH, time_limit_s=30)
        assert result.outcome is PlanOutcome.UNSOLVABLE, goal.pddl
