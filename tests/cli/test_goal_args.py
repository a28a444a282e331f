"""Action goals from `--action`/`--arg`: filling, naming, sets, defaults and errors."""

from __future__ import annotations

import argparse

import pytest

from schemas.goals import ArgumentChoice, PddlGoal
from services.cli.goal_args import (
    GoalArgumentError,
    action_goal,
    add_goal_arguments,
    check_goal_names,
    goal_from_args,
)
from services.pddl import Domain


def objects_of(goal) -> list[tuple[str, ...]]:
    return [a.objects for a in goal.arguments]


def test_values_fill_the_parameters_with_more_than_one_candidate(
    domain: Domain, two_cups: dict[str, str]
) -> None:
    goal = action_goal(domain, two_cups, "drop", ["cup2", "dining-table"])
    assert goal.action == "drop"
    assert objects_of(goal) == [("omnirob",), ("cup2",), ("dining-table",)]
    assert goal.pddl == "(and (arm-empty omnirob) (= (position cup2) dining-table))"


def test_a_sole_candidate_takes_a_value_only_if_it_is_that_object(
    domain: Domain, fetch_cup: dict[str, str]
) -> None:
    # One cup in the world: ?t is filled automatically, and `cup1` may still be given.
    short = action_goal(domain, fetch_cup, "drop", ["dining-table"])
    spelled = action_goal(domain, fetch_cup, "drop", ["cup1", "dining-table"])
    full = action_goal(domain, fetch_cup, "drop", ["omnirob", "cup1", "dining-table"])
    assert short == spelled == full
    assert objects_of(short) == [("omnirob",), ("cup1",), ("dining-table",)]


def test_a_named_parameter_and_a_set_of_objects(domain: Domain, two_cups: dict[str, str]) -> None:
    goal = action_goal(domain, two_cups, "drop", ["?f=shelf-right,dining-table", "cup1,cup2"])
    assert objects_of(goal) == [("omnirob",), ("cup1", "cup2"), ("dining-table", "shelf-right")]
    assert goal.arguments[2] == ArgumentChoice(
        objects=("dining-table", "shelf-right"),
        formula="x ∈ {dining-table, shelf-right}",
        words="dining-table or shelf-right",
    )
    assert goal.pddl.startswith("(exists (?t - transportable ?f - furniture)")
    assert action_goal(domain, two_cups, "drop", ["f=dining-table"]).arguments[2].objects == (
        "dining-table",
    )


def test_parameters_not_given_accept_every_object_of_their_type(
    domain: Domain, two_cups: dict[str, str]
) -> None:
    goal = action_goal(domain, two_cups, "give", [])
    _robot, thing, human = goal.arguments
    assert thing == ArgumentChoice(
        objects=("cup1", "cup2"), formula="transportable(x)", words="any transportable"
    )
    assert human.objects == ("friend", "me")
    # Sets that are the whole type need no choice predicate in the compiled goal.
    assert "choice-" not in goal.pddl


def test_goal_from_args_shares_the_parser(domain: Domain, two_cups: dict[str, str]) -> None:
    parser = argparse.ArgumentParser()
    add_goal_arguments(parser)
    raw = goal_from_args(parser.parse_args(["(arm-empty omnirob) "]), None, {})
    assert raw == PddlGoal(pddl="(arm-empty omnirob)")
    action = goal_from_args(
        parser.parse_args(["--action", "give", "--arg", "cup1", "--arg", "me"]), domain, two_cups
    )
    assert objects_of(action) == [("omnirob",), ("cup1",), ("me",)]
    for argv, message in [
        ([], "either a PDDL goal or --action"),
        (["(arm-empty omnirob)", "--action", "drop"], "either a PDDL goal or --action"),
        (["(arm-empty omnirob)", "--arg", "cup1"], "--arg needs --action"),
    ]:
        with pytest.raises(GoalArgumentError, match=message):
            goal_from_args(parser.parse_args(argv), domain, two_cups)


@pytest.mark.parametrize(
    ("action", "values", "message"),
    [
        ("fly", [], "unknown action 'fly' (known: approach, arrange,"),
        ("drop", ["me"], "?t of drop must be a transportable: 'me' is a human"),
        (
            "drop",
            ["cup1", "me"],
            "?f of drop must be a furniture: 'me' is a human (the furnitures: dining-table, ",
        ),
        ("drop", ["cup7"], "--arg 'cup7': unknown object 'cup7' (did you mean cup1 or cup2?;"),
        ("drop", ["cup1", "dinning-table"], "unknown object 'dinning-table' (did you mean dining"),
        ("drop", ["cup", "dining-table"], "unknown object 'cup' (did you mean cup1 or cup2?;"),
        ("dorp", [], "unknown action 'dorp' (did you mean drop?; known: approach, arrange,"),
        (
            "drop",
            ["cup1", "dining-table", "kitchen"],
            "drop takes 2 unnamed --arg value(s) (?t ?f), got 3",
        ),
        ("drop", ["?x=cup1"], "drop has no parameter '?x' (parameters: ?r - robot ?t"),
        ("drop", ["?t=cup1", "t=cup2"], "?t is given twice"),
        ("drop", ["cup1,,cup2"], "an empty object name"),
        ("drop", ["?f=cup1"], "?f of drop must be a furniture: 'cup1' is a cup"),
    ],
)
def test_errors_name_the_value_and_what_was_expected(
    domain: Domain, two_cups: dict[str, str], action: str, values: list[str], message: str
) -> None:
    with pytest.raises(GoalArgumentError) as error:
        action_goal(domain, two_cups, action, values)
    assert message in str(error.value)


@pytest.mark.parametrize(
    ("pddl", "message"),
    [
        ("(= (position cup2) dining-table)", None),
        ("(= (position cup3) dining-table)", "unknown object 'cup3' (did you mean cup1 or cup2?;"),
        ("(= (positon cup1) dining-table)", "unknown predicate or function 'positon' (did you"),
        ("(exists (?t - cup) (= (position ?t) shelf-left))", None),
        ("(and (arm-empty omnirob) (not (= (position cup1) nowhere)))", None),
        ("(exists (?t - cupp) (= (position ?t) x))", "unknown object 'cupp'"),
    ],
)
def test_the_names_of_a_pddl_goal_are_checked_with_suggestions(
    domain: Domain, two_cups: dict[str, str], pddl: str, message: str | None
) -> None:
    if message is None:
        check_goal_names(pddl, domain, two_cups)
        return
    with pytest.raises(GoalArgumentError) as error:
        check_goal_names(pddl, domain, two_cups)
    assert message in str(error.value)
