"""Goals re-evaluated in a changed world: sets chosen by description follow the world,
objects singled out stay, and a description nothing fits any more is an error."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.goals import GoalMenu, Vocabulary
from services.goals.sessions import wire_goal
from services.pddl import Problem, load_domain, load_problem
from services.world.resolve import InvalidGoal, refresh_goal

HOUSEHOLD = Path(__file__).resolve().parents[2] / "domains" / "household"
DOMAIN = load_domain(HOUSEHOLD / "domain.pddl")
S1 = load_problem(HOUSEHOLD / "scenarios" / "s1-move-to-garden.pddl", DOMAIN)


def things_on_the_bathroom_shelf():
    """drop(the robot, any thing on the bathroom shelf, any furniture), as a menu gives it."""
    menu = GoalMenu(S1, vocabulary=Vocabulary.load(HOUSEHOLD / "vocabulary.toml", DOMAIN))
    menu.choose("drop")
    menu.choose("on the bathroom shelf")
    while not menu.is_complete:
        menu.any()
    return wire_goal(menu)


def moved(problem: Problem, obj: str, to: str) -> Problem:
    return problem.with_init(problem.init.set_value("position", (obj,), to))


def test_a_set_chosen_by_description_carries_its_condition() -> None:
    goal = things_on_the_bathroom_shelf()
    robot, things, _furniture = goal.arguments
    assert robot.condition == "", "a single object is kept as it is"
    assert things.objects == ("glass5", "vase3")
    assert "(= (position ?x) bathroom-shelf)" in things.condition
    assert refresh_goal(goal, S1).changes == ()


def test_the_set_follows_the_world() -> None:
    goal = things_on_the_bathroom_shelf()
    refreshed = refresh_goal(goal, moved(S1, "glass5", "couch-table"))
    assert refreshed.goal.arguments[1].objects == ("vase3",)
    assert refreshed.changes == ("?t (a thing on the bathroom shelf): glass5, vase3 -> vase3",)
    assert "choice-drop-t" not in refreshed.goal.pddl, "one object left: no choice set"
    later = refresh_goal(goal, moved(moved(S1, "glass5", "shelf-left"), "cup1", "bathroom-shelf"))
    assert later.goal.arguments[1].objects == ("cup1", "vase3")


def test_a_description_nothing_fits_any_more_is_refused_in_words() -> None:
    goal = things_on_the_bathroom_shelf()
    empty = moved(moved(S1, "glass5", "couch-table"), "vase3", "couch-table")
    with pytest.raises(InvalidGoal, match="nothing is a thing on the bathroom shelf any more"):
        refresh_goal(goal, empty)


def test_goals_without_descriptions_are_unchanged() -> None:
    from schemas.goals import PddlGoal

    raw = PddlGoal(pddl="(= (position cup1) shelf-left)")
    assert refresh_goal(raw, S1).goal is raw
