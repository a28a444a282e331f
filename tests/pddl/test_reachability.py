"""Relaxed reachability against Fast Downward's translator on small tasks, and on
random small worlds (hypothesis; the seed of each world is in its falsifying example)."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.pddl import Fact, load_problem, parse_problem, relaxed_reachability
from tests.pddl.conftest import CORPUS, DATA
from tests.pddl.translator import check_against_translator
from tests.pddl.worlds import household_problem


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_same_atoms_and_instances_as_fast_downward(domains, name):
    check_against_translator(load_problem(DATA / CORPUS[name], domains[name]))


@settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(objects=st.integers(min_value=3, max_value=14), seed=st.integers(0, 10_000))
def test_random_households_match_fast_downward(domains, objects, seed):
    check_against_translator(parse_problem(household_problem(objects, seed), domains["household"]))


def test_static_negative_precondition_prunes(domains):
    problem = load_problem(DATA / "lamps-problem.pddl", domains["lamps"])
    reach = relaxed_reachability(problem)
    assert reach.candidates("flip", 0, [None, None]) == {"s1"}
    assert not reach.holds(Fact("on", ("l3",)))
    assert reach.holds(Fact("on", ("l1",)))


def test_candidates_respect_chosen_sets(domains):
    problem = load_problem(DATA / "household-problem.pddl", domains["household"])
    reach = relaxed_reachability(problem)
    glasses = frozenset({"glass1"})
    assert reach.candidates("give", 2, [None, glasses, None]) == {"me", "friend"}
    assert reach.candidates("pour", 3, [None, None, glasses, None, None]) == {"red-wine"}
    assert reach.candidates("approach", 1, [None, None, frozenset({"garden"})]) == {"friend"}
    assert not reach.has_instance("drop", [None, frozenset({"rose1"}), frozenset({"me"})])
    assert reach.instance_count("give", [None, None, None], limit=3) == 3


def test_reachability_from_another_state(domains):
    problem = load_problem(DATA / "fetch-problem.pddl", domains["fetch"])
    stranded = problem.init.without_facts([Fact("arm-empty", ("omnirob",))])
    reach = relaxed_reachability(problem, stranded)
    assert not reach.holds(Fact("position", ("cup01", "table01")))
    assert reach.holds(Fact("at", ("omnirob", "table01")))


@pytest.mark.slow
@pytest.mark.parametrize(("objects", "explore_s"), [(1_000, 0.5), (10_000, 5.0)])
def test_large_worlds_are_fast_and_stay_factorised(domains, objects, explore_s):
    """Generous bounds for a shared machine; the targets are 0.1 s and 1.5 s."""
    import time

    problem = parse_problem(household_problem(objects, seed=7), domains["household"])
    start = time.perf_counter()
    reach = relaxed_reachability(problem)
    assert time.perf_counter() - start < explore_s
    flowers = problem.objects_of_type("flower")
    vases = problem.objects_of_type("vase")
    assert len(reach.args_of("position")) >= len(flowers) * len(vases)
    assert reach.store_size().boxes < 200
