"""Fixtures: the hand-made mini household (tests/goals/data) and session helpers."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.goals import GoalMenu, Vocabulary
from services.goals.world import World, world_for
from services.pddl import Domain, Problem, load_domain, load_problem

DATA = Path(__file__).parent / "data"
MINI_DOMAIN = DATA / "mini-domain.pddl"
MINI_PROBLEM = DATA / "mini-problem.pddl"
MINI_VOCABULARY = DATA / "mini-vocabulary.toml"


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain(MINI_DOMAIN)


@pytest.fixture(scope="session")
def problem(domain: Domain) -> Problem:
    return load_problem(MINI_PROBLEM, domain)


@pytest.fixture(scope="session")
def vocabulary(domain: Domain) -> Vocabulary:
    return Vocabulary.load(MINI_VOCABULARY, domain)


@pytest.fixture
def world(problem: Problem) -> World:
    return world_for(problem)


@pytest.fixture
def session(problem: Problem, vocabulary: Vocabulary) -> GoalMenu:
    return GoalMenu(problem, vocabulary=vocabulary)
