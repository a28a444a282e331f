"""Every domain of the feature corpus against Fast Downward's translator (atoms and
relaxed-applicable actions) and its search (the plan replays to the goal in refplan's
semantics), and through the writer."""

import pytest

from services.pddl import (
    PlanOutcome,
    compile_task,
    parse_domain,
    parse_problem,
    run_fast_downward,
    write_domain,
    write_problem,
)
from tests.pddl.features import NAMES, load, reaches_goal
from tests.pddl.translator import check_against_translator


@pytest.mark.parametrize("name", NAMES)
def test_round_trip(name):
    problem = load(name)
    domain = parse_domain(write_domain(problem.domain))
    assert domain == problem.domain
    assert parse_problem(write_problem(problem), domain) == problem


@pytest.mark.parametrize("name", NAMES)
def test_reachability_matches_fast_downward(name):
    check_against_translator(load(name))


@pytest.mark.integration
@pytest.mark.parametrize("name", NAMES)
def test_fast_downward_plan_reaches_the_goal(name):
    problem = load(name)
    result = run_fast_downward(compile_task(problem.domain, problem), time_limit_s=30)
    assert result.outcome is PlanOutcome.SOLVED, result.output_tail
    assert reaches_goal(problem, result.steps)
