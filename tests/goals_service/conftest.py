"""Fixtures: the mini household of tests/goals (a hand-made world with three cups)."""

from __future__ import annotations

import pytest

from services.goals import Vocabulary
from services.goals.sessions import SessionTable
from services.pddl import Domain, Problem, load_domain, load_problem
from tests.goals.conftest import MINI_DOMAIN, MINI_PROBLEM, MINI_VOCABULARY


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
def table(problem: Problem, vocabulary: Vocabulary) -> SessionTable:
    return SessionTable(problem, vocabulary)
