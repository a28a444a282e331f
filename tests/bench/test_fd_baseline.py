"""The capped Fast Downward exploration child, on a tiny hand-made task."""

from __future__ import annotations

import pytest

from services.bench.errors import BenchError
from services.bench.fd_baseline import FdExploreStatus, explore_in_child

pytestmark = pytest.mark.integration

# Two rooms, one ball, one gripper: 3 reachable ground actions (move a->b, move b->a,
# pick in a); the ball can never be dropped, so `drop` has no ground instance.
DOMAIN = """
(define (domain tiny)
  (:requirements :strips :typing)
  (:types room ball)
  (:predicates (robot-in ?r - room) (ball-in ?b - ball ?r - room) (holding ?b - ball)
               (door ?from ?to - room) (can-drop ?r - room))
  (:action move :parameters (?from ?to - room)
    :precondition (and (robot-in ?from) (door ?from ?to))
    :effect (and (robot-in ?to) (not (robot-in ?from))))
  (:action pick :parameters (?b - ball ?r - room)
    :precondition (and (robot-in ?r) (ball-in ?b ?r))
    :effect (and (holding ?b) (not (ball-in ?b ?r))))
  (:action drop :parameters (?b - ball ?r - room)
    :precondition (and (robot-in ?r) (holding ?b) (can-drop ?r))
    :effect (and (ball-in ?b ?r) (not (holding ?b)))))
"""
PROBLEM = """
(define (problem tiny-1) (:domain tiny)
  (:objects a b - room ball1 - ball)
  (:init (robot-in a) (ball-in ball1 a) (door a b) (door b a))
  (:goal (holding ball1)))
"""


@pytest.fixture
def task(tmp_path):
    domain, problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text(DOMAIN)
    problem.write_text(PROBLEM)
    return domain, problem


def test_exploration_counts_the_reachable_ground_actions(task):
    result = explore_in_child(*task)
    assert result.status is FdExploreStatus.OK and result.cap is None
    assert result.ground_actions == 3
    assert result.explore_s is not None and result.explore_s >= 0
    assert result.explore_cpu_s is not None and result.explore_cpu_s >= 0


def test_a_starved_child_is_stopped_by_the_wall_clock(task):
    result = explore_in_child(*task, time_cap_s=0.01)
    assert (result.status, result.cap) == (FdExploreStatus.OVER_CAP, "wall")


# Every 4-tuple of 40 objects is a ground action: 2.56 million of them, far beyond 150 MB.
WIDE_DOMAIN = """
(define (domain wide) (:requirements :strips)
  (:predicates (thing ?x) (seen ?a ?b ?c ?d))
  (:action see :parameters (?a ?b ?c ?d)
    :precondition (and (thing ?a) (thing ?b) (thing ?c) (thing ?d))
    :effect (seen ?a ?b ?c ?d)))
"""


@pytest.fixture
def wide_task(tmp_path):
    domain, problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text(WIDE_DOMAIN)
    things = [f"o{i}" for i in range(40)]
    problem.write_text(
        f"(define (problem wide-40) (:domain wide) (:objects {' '.join(things)})"
        f" (:init {' '.join(f'(thing {t})' for t in things)}) (:goal (seen o0 o0 o0 o0)))"
    )
    return domain, problem


def test_cpu_time_cap_stops_the_child(wide_task):
    result = explore_in_child(*wide_task, time_cap_s=1, memory_cap_mb=4096)
    assert (result.status, result.cap) == (FdExploreStatus.OVER_CAP, "time")


def test_memory_cap_stops_the_child(wide_task):
    # The CPU cap only bounds the test's time, should the child stall at the memory cap.
    result = explore_in_child(*wide_task, time_cap_s=30, memory_cap_mb=150)
    assert (result.status, result.cap) == (FdExploreStatus.OVER_CAP, "memory")


def test_a_broken_task_is_an_error_quoting_the_file(task, tmp_path):
    domain, _ = task
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (problem x) (:domain tiny) (:objects a - nosuchtype")
    with pytest.raises(BenchError, match=r"broken\.pddl"):
        explore_in_child(domain, broken)
