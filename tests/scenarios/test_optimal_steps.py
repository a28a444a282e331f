"""The catalogue's optimal_steps are what the goal engine's exact optimum computes."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.bench.steps_bench import scenario_steps, state_after
from services.goals import Vocabulary
from services.pddl import load_domain, load_problem
from services.scenarios.catalogue import load_catalogue

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"
SCENARIOS = load_catalogue(HOUSEHOLD / "scenarios" / "scenarios.toml")


@pytest.mark.integration  # S5's second goal starts where Fast Downward's plan leaves off
@pytest.mark.parametrize("scenario", SCENARIOS.values(), ids=lambda s: s.name)
def test_optimal_steps_match_the_exact_optimum(scenario):
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    vocabulary = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)
    greedy, optimal = scenario_steps(scenario, domain, vocabulary)
    assert scenario.optimal_steps == optimal
    assert optimal <= greedy


@pytest.mark.integration
def test_s5_pour_then_give_hands_red_wine_to_the_friend():
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    scenario = SCENARIOS["s5-red-wine-for-friend"]
    problem = load_problem(scenario.problem, domain)
    poured = state_after(problem, problem.init, scenario.goals[0])
    assert poured.value("contains", ("glass1",)) == "red-wine"
    given = state_after(problem, poured, scenario.goals[1])
    assert given.value("position", ("glass1",)) == "friend"
    assert given.value("contains", ("glass1",)) == "red-wine"
