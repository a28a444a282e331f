"""The catalogue's optimal_steps are what the goal engine's exact optimum computes."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.bench.steps_bench import scenario_steps
from services.goals import Vocabulary
from services.pddl import load_domain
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
