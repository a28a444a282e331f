"""Actions whose effects are conditional, universal or deletes (services/world/
goal_effects.py): described by what they do when the conditions are static, otherwise
not offered, with the reason said."""

import pytest

from schemas.goals import ActionGoal, ArgumentChoice
from services.goals import EntryKind, GoalMenu
from services.pddl import PlanOutcome, parse_domain, parse_problem, run_fast_downward
from services.pddl.semantics import holds, successor
from services.world.goal_condition import compile_goal
from services.world.goal_effects import NoGoalEffect, why_no_goal
from services.world.resolve import InvalidGoal, resolve_goal

HANGAR = """
(define (domain hangar)
  (:requirements :adl)
  (:types plane day airport lift)
  (:predicates (at ?p - plane ?d - day ?a - airport) (today ?d - day) (done ?p - plane)
               (boarded ?p - plane) (served ?p - plane) (up ?l - lift))
  ; static condition: the planes at the airport on the day are serviced
  (:action service
    :parameters (?d - day ?a - airport)
    :precondition (today ?d)
    :effect (forall (?p - plane) (when (at ?p ?d ?a) (done ?p))))
  ; dynamic condition: what it serves depends on who boarded before
  (:action unload
    :parameters (?a - airport)
    :precondition (and)
    :effect (forall (?p - plane) (when (boarded ?p) (and (not (boarded ?p)) (served ?p)))))
  (:action lower
    :parameters (?l - lift)
    :precondition (up ?l)
    :effect (not (up ?l)))
  (:action board
    :parameters (?p - plane)
    :precondition (and)
    :effect (boarded ?p)))
"""

PROBLEM = """
(define (problem hangar-week) (:domain hangar)
  (:objects p1 p2 - plane mon tue - day north south - airport l1 - lift)
  (:init (today mon) (today tue) (at p1 mon north) (at p2 mon north) (up l1)))
"""


@pytest.fixture(scope="module")
def problem():
    return parse_problem(PROBLEM, parse_domain(HANGAR))


def test_static_conditional_effects_are_the_goal(problem):
    service = problem.domain.actions["service"]
    assert why_no_goal(problem.domain, service) is None
    goal = compile_goal(problem, service, [("mon",), ("north",)])
    assert "(forall (?p - plane) (imply (at ?p mon north) (done ?p)))" in goal.pddl
    assert not holds(goal.condition, problem.init, problem)
    after = successor(service, ("mon", "north"), problem.init, problem)
    assert holds(goal.condition, after, problem)


def test_a_binding_where_the_action_does_nothing_never_meets_the_goal(problem):
    service = problem.domain.actions["service"]
    nothing = compile_goal(problem, service, [("tue",), ("south",)])
    after = successor(service, ("tue", "south"), problem.init, problem)
    assert not holds(nothing.condition, after, problem)  # no plane is serviced


def test_actions_without_a_goal_say_why(problem):
    domain = problem.domain
    unload = why_no_goal(domain, domain.actions["unload"])
    assert unload is not None and "(served ?p) only when (boarded ?p)" in unload
    lower = why_no_goal(domain, domain.actions["lower"])
    assert lower is not None and "only delete" in lower
    with pytest.raises(NoGoalEffect, match="no goal to ask for"):
        compile_goal(problem, domain.actions["lower"], [("l1",)])
    goal = ActionGoal(action="unload", arguments=(ArgumentChoice(objects=("north",)),), pddl="")
    with pytest.raises(InvalidGoal, match="what it does depends on when it is done"):
        resolve_goal(goal, problem)


def test_the_root_menu_offers_only_actions_with_a_goal(problem):
    menu = GoalMenu(problem)
    offered = {e.label for e in menu.menu.entries if e.kind is EntryKind.ACTION}
    assert offered == {"service", "board"}


@pytest.mark.integration
def test_fast_downward_plans_a_conditional_goal(problem):
    service = problem.domain.actions["service"]
    goal = compile_goal(problem, service, [("mon", "tue"), ("north", "south")])
    result = run_fast_downward(goal.task(problem), time_limit_s=20)
    assert result.outcome is PlanOutcome.SOLVED, result.output_tail
    assert [(s.action, s.args) for s in result.steps] == [("service", ("mon", "north"))]
