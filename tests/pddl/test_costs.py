"""Action costs (``:action-costs``): read, written, given meaning, and optimised by Fast
Downward, on the roads domain of the feature corpus."""

from dataclasses import replace

import pytest

from services.pddl import (
    Fact,
    FluentTerm,
    PddlSemanticError,
    PddlSyntaxError,
    PlanOutcome,
    UnsupportedFeatureError,
    compile_task,
    parse_domain,
    parse_problem,
    run_fast_downward,
)
from services.pddl.semantics import action_cost, plan_cost
from tests.pddl.features import load, reaches_goal

PROBLEM = load("roads")
DOMAIN = PROBLEM.domain
ACTIONS = DOMAIN.actions


def test_costs_are_read():
    assert ACTIONS["drive"].cost == FluentTerm("road-length", ("?a", "?b"))
    assert ACTIONS["load"].cost == 1
    assert ACTIONS["unload"].cost is None
    assert set(DOMAIN.numeric_functions) == {"total-cost", "road-length"}
    assert "road-length" not in DOMAIN.functions
    assert PROBLEM.numbers[Fact("road-length", ("a", "d"))] == 10
    assert PROBLEM.numbers[Fact("total-cost", ())] == 0
    assert PROBLEM.metric == FluentTerm("total-cost", ())
    assert not any(f.predicate == "road-length" for f in PROBLEM.init)


def test_action_and_plan_costs():
    assert action_cost(ACTIONS["drive"], ("t1", "a", "b"), PROBLEM) == 2
    assert action_cost(ACTIONS["load"], ("p1", "t1", "a"), PROBLEM) == 1
    assert action_cost(ACTIONS["unload"], ("p1", "t1", "a"), PROBLEM) == 0
    steps = [("load", ("p1", "t1", "a")), ("drive", ("t1", "a", "d"))]
    assert plan_cost(PROBLEM, steps) == 11
    assert plan_cost(replace(PROBLEM, metric=None), steps) == 2
    with pytest.raises(PddlSemanticError, match=r"\(road-length d a\), which has no value"):
        action_cost(ACTIONS["drive"], ("t1", "d", "a"), PROBLEM)


@pytest.mark.integration
def test_fast_downward_finds_the_cheapest_plan_and_reports_its_cost():
    result = run_fast_downward(compile_task(DOMAIN, PROBLEM), time_limit_s=30)
    assert result.outcome is PlanOutcome.SOLVED, result.output_tail
    assert [s.action for s in result.steps] == ["load", "drive", "drive", "drive", "unload"]
    assert result.cost == 7 == plan_cost(PROBLEM, ((s.action, s.args) for s in result.steps))
    assert reaches_goal(PROBLEM, result.steps)


@pytest.mark.integration
def test_without_a_metric_every_action_costs_one():
    unit = replace(PROBLEM, metric=None)
    result = run_fast_downward(compile_task(DOMAIN, unit), time_limit_s=30)
    assert result.outcome is PlanOutcome.SOLVED, result.output_tail
    assert result.cost == 3 == len(result.steps)


DOMAIN_HEAD = (
    "(define (domain d) (:requirements :action-costs) (:predicates (p ?x))"
    " (:functions (total-cost) (fuel ?x) - number (where ?x) - object)"
)


@pytest.mark.parametrize(
    ("effect", "error", "message"),
    [
        ("(increase (fuel ?x) 1)", UnsupportedFeatureError, "only supported as '\\(increase"),
        ("(decrease (total-cost) 1)", UnsupportedFeatureError, "numeric effect 'decrease'"),
        ("(when (p ?x) (increase (total-cost) 1))", UnsupportedFeatureError, "top level"),
        ("(increase (total-cost) 1.5)", UnsupportedFeatureError, "fractional number '1.5'"),
        ("(increase (total-cost) -2)", PddlSemanticError, "negative number '-2'"),
        ("(increase (total-cost) (+ 1 (fuel ?x)))", UnsupportedFeatureError, "arithmetic"),
        ("(increase (total-cost) (where ?x))", PddlSemanticError, "object-valued function"),
        ("(and (increase (total-cost) 1) (increase (total-cost) 2))", PddlSemanticError, "second"),
        ("(assign (fuel ?x) 1)", UnsupportedFeatureError, "only supported in action costs"),
    ],
)
def test_unsupported_numeric_effects_are_named(effect, error, message):
    text = f"{DOMAIN_HEAD} (:action a :parameters (?x) :effect {effect}))"
    with pytest.raises(error, match=message) as caught:
        parse_domain(text, filename="d.pddl")
    assert caught.value.location is not None


def test_numeric_conditions_are_refused_by_name():
    text = f"{DOMAIN_HEAD} (:action a :parameters (?x) :precondition (> (fuel ?x) 0)))"
    with pytest.raises(UnsupportedFeatureError, match="numeric comparison '>'"):
        parse_domain(text, filename="d.pddl")


@pytest.mark.parametrize(
    ("metric", "error"),
    [
        ("(:metric maximize (total-cost))", UnsupportedFeatureError),
        ("(:metric minimize (fuel a))", UnsupportedFeatureError),
        ("(:metric (total-cost))", PddlSyntaxError),
    ],
)
def test_other_metrics_are_refused(metric, error):
    domain = parse_domain(f"{DOMAIN_HEAD})")
    with pytest.raises(error, match=r"^p\.pddl:1:\d+: "):
        parse_problem(f"(define (problem q) (:domain d) (:objects a) {metric})", domain, "p.pddl")


def test_a_numeric_fluent_has_one_initial_value():
    domain = parse_domain(f"{DOMAIN_HEAD})")
    with pytest.raises(PddlSemanticError, match=r"\(fuel a\) is given two values in :init"):
        parse_problem(
            "(define (problem q) (:domain d) (:objects a) (:init (= (fuel a) 1) (= (fuel a) 2)))",
            domain,
        )
