"""Fixtures: the mini household of tests/goals (a hand-made world with three cups)."""

from __future__ import annotations

import pytest

from services.goals import Vocabulary
from services.goals.sessions import SessionTable
from services.pddl import Problem
from tests.goals import conftest as mini

# The mini household's fixtures, shared with tests/goals.
domain, problem, vocabulary = mini.domain, mini.problem, mini.vocabulary


@pytest.fixture
def table(problem: Problem, vocabulary: Vocabulary) -> SessionTable:
    return SessionTable(problem, vocabulary)
