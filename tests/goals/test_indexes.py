"""Per-state indexes are shared only through the IndexCache a caller passes in."""

from __future__ import annotations

import pytest

from services.goals import GoalMenu, IndexCache, SessionError, Vocabulary
from services.goals.sessions import SessionTable
from services.pddl import Problem, State, parse_problem
from tests.goals.conftest import MINI_PROBLEM


def moved(problem: Problem, thing: str) -> State:
    """The initial state with ``thing`` (on the table there) moved to the shelf."""
    assert problem.init.value("position", (thing,)) == "table"
    return problem.init.set_value("position", (thing,), "shelf")


def test_sessions_given_no_cache_share_nothing(problem: Problem, vocabulary: Vocabulary) -> None:
    first = GoalMenu(problem, vocabulary=vocabulary)
    second = GoalMenu(problem, vocabulary=vocabulary)
    assert first.indexes is not second.indexes
    assert first.index is not second.index and first.world is not second.world


def test_sessions_given_one_cache_share_each_state_index(
    problem: Problem, vocabulary: Vocabulary
) -> None:
    cache = IndexCache(problem, vocabulary)
    first = GoalMenu(problem, vocabulary=vocabulary, indexes=cache)
    second = GoalMenu(problem, indexes=cache)  # the cache's vocabulary
    assert second.vocabulary is vocabulary
    assert first.index is second.index and cache.built == 1
    state = moved(problem, "cup1")
    first.rebase(state)
    second.rebase(state)
    assert first.index is second.index and first.index.state == state
    assert cache.built == 2


def test_the_cache_keeps_the_most_recently_used_states(problem: Problem) -> None:
    cache = IndexCache(problem, capacity=2)
    initial = cache.index(problem.init)
    cup1 = cache.index(moved(problem, "cup1"))
    assert cache.index(problem.init) is initial  # used again: now the most recent
    cache.index(moved(problem, "cup2"))  # drops the cup1 state, the least recent
    assert cache.index(problem.init) is initial
    assert cache.index(moved(problem, "cup1")) is not cup1
    assert cache.built == 4


def test_a_cache_serves_only_its_problem_and_vocabulary(
    problem: Problem, vocabulary: Vocabulary
) -> None:
    cache = IndexCache(problem, vocabulary)
    other = parse_problem(MINI_PROBLEM.read_text(), problem.domain, "<copy>")
    with pytest.raises(SessionError, match="belongs to problem 'mini-1'"):
        GoalMenu(other, indexes=cache)
    with pytest.raises(SessionError, match="another vocabulary"):
        GoalMenu(problem, vocabulary=Vocabulary.default(), indexes=cache)
    with pytest.raises(ValueError, match="at least one state, not 0"):
        IndexCache(problem, capacity=0)


def test_the_session_table_builds_one_index_per_world_for_all_its_sessions(
    problem: Problem, vocabulary: Vocabulary
) -> None:
    table = SessionTable(problem, vocabulary)
    for _ in range(3):
        table.open()
    table.choose("s1", "grasp")
    assert table.indexes.built == 1
    views = table.update(moved(problem, "cup1"), revision=1)
    assert len(views) == 3 and table.indexes.built == 2
    table.open()
    assert table.indexes.built == 2, "a session opened later reads the same index"
