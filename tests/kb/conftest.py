from __future__ import annotations

from pathlib import Path

import pytest

from services.kb.knowledge import KnowledgeBase
from services.pddl import Domain, Problem, load_domain, load_problem
from tests.kb.tiny_disk import tiny_disk  # noqa: F401  (a fixture for the tests here)

REPO = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"
DOMAIN = REPO / "domains" / "household" / "domain.pddl"
PROBLEM = REPO / "domains" / "household" / "problems" / "fetch-cup.pddl"
REGIONS = DATA / "regions.toml"


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain(DOMAIN)


@pytest.fixture(scope="session")
def problem(domain: Domain) -> Problem:
    return load_problem(PROBLEM, domain)


@pytest.fixture
def kb(domain: Domain, problem: Problem) -> KnowledgeBase:
    return KnowledgeBase(domain, problem)
