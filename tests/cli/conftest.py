"""Fixtures: the household domain with the fetch-cup world, and a wider one."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.pddl import Domain, load_domain, load_problem

REPO = Path(__file__).resolve().parents[2]
DOMAIN = REPO / "domains" / "household" / "domain.pddl"
PROBLEM = REPO / "domains" / "household" / "problems" / "fetch-cup.pddl"


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain(DOMAIN)


@pytest.fixture(scope="session")
def fetch_cup(domain: Domain) -> dict[str, str]:
    """The kb's objects of fetch-cup (problem objects and domain constants)."""
    return dict(load_problem(PROBLEM, domain).all_objects())


@pytest.fixture(scope="session")
def two_cups(fetch_cup: dict[str, str]) -> dict[str, str]:
    return {**fetch_cup, "cup2": "cup", "friend": "human"}
