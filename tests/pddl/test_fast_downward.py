"""Compiled tasks are solved by the real Fast Downward and plans map back."""

import pytest

from services.pddl import (
    And,
    Atom,
    Equals,
    Exists,
    Fact,
    FluentTerm,
    GroundStep,
    Parameter,
    PddlSemanticError,
    PlanOutcome,
    compile_task,
    load_problem,
    run_fast_downward,
)
from services.pddl.fast_downward import outcome_of
from tests.pddl.conftest import CORPUS, DATA

pytestmark = pytest.mark.integration

EXPECTED_COST = {"blocks": 6, "fetch": 3, "household": 12, "lamps": 2}


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_corpus_is_solved_optimally(domains, name):
    problem = load_problem(DATA / CORPUS[name], domains[name])
    result = run_fast_downward(compile_task(domains[name], problem), time_limit_s=30)
    assert result.outcome is PlanOutcome.SOLVED, result.output_tail
    assert result.cost == EXPECTED_COST[name] == len(result.steps)
    assert all(step.action in domains[name].actions for step in result.steps)


def test_plan_maps_back_to_original_names(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    result = run_fast_downward(compile_task(domains["fetch"], problem))
    assert result.steps == (
        GroundStep("grasp", ("omnirob", "cup01", "shelf02")),
        GroundStep("approach", ("omnirob", "table01")),
        GroundStep("drop", ("omnirob", "cup01", "table01")),
    )


def test_goal_with_helper_choice_set(domains):
    """The planner picks the cheapest binding among the objects a menu left open."""
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    goal = Exists(
        (Parameter("?x"), Parameter("?y")),
        And(
            (
                Atom("choice0", ("?x",)),
                Atom("choice1", ("?y",)),
                Equals(FluentTerm("position", ("?x",)), "?y"),
            )
        ),
    )
    extra = [Fact("choice0", ("cup01",)), Fact("choice0", ("bottle01",))]
    extra += [Fact("choice1", ("table01",))]
    result = run_fast_downward(compile_task(domains["fetch"], problem, goal, extra))
    assert result.outcome is PlanOutcome.SOLVED
    assert result.steps[0] == GroundStep("grasp", ("omnirob", "cup01", "shelf02"))
    assert result.cost == 3


def test_unsolvable_goal(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    goal = Equals(FluentTerm("position", ("cup01",)), "omnirob")
    result = run_fast_downward(compile_task(domains["fetch"], problem, goal))
    assert result.outcome is PlanOutcome.UNSOLVABLE
    assert result.steps == ()


def test_goal_is_checked_before_planning(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    with pytest.raises(PddlSemanticError, match="unknown predicate 'on'"):
        compile_task(domains["fetch"], problem, Atom("on", ("cup01",)))


@pytest.mark.parametrize(
    ("code", "outcome"),
    [
        (0, PlanOutcome.SOLVED),
        (1, PlanOutcome.SOLVED),
        (10, PlanOutcome.UNSOLVABLE),
        (11, PlanOutcome.UNSOLVABLE),
        (12, PlanOutcome.SEARCH_INCOMPLETE),
        (13, PlanOutcome.SEARCH_INCOMPLETE),
        (20, PlanOutcome.OUT_OF_MEMORY),
        (22, PlanOutcome.OUT_OF_MEMORY),
        (23, PlanOutcome.TIMEOUT),
        (31, PlanOutcome.ERROR),
        (35, PlanOutcome.ERROR),
        (-9, PlanOutcome.ERROR),
    ],
)
def test_exit_codes(code, outcome):
    assert outcome_of(code) is outcome


def test_the_library_outcome_is_the_wire_outcome():
    from schemas import plans

    assert PlanOutcome is plans.PlanOutcome


@pytest.mark.parametrize(
    ("search", "code", "reason"),
    [
        # Enforced hill climbing is incomplete: stuck, it has proved nothing.
        ("ehc(goalcount())", 12, "incomplete and found no plan"),
        # The goal needs 3 steps; a bound of 2 excludes every plan, not every world.
        ("astar(blind(), bound=2)", 13, "cost bound"),
    ],
)
def test_a_search_that_proved_nothing_is_not_unsolvable(domains, search, code, reason):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    goal = None
    if code == 12:  # unreachable, but not by delete relaxation
        goal = Equals(FluentTerm("position", ("cup01",)), "omnirob")
    result = run_fast_downward(compile_task(domains["fetch"], problem, goal), ("--search", search))
    assert (result.outcome, result.exit_code) == (PlanOutcome.SEARCH_INCOMPLETE, code)
    assert reason in result.reason and "not proved unsolvable" in result.reason
