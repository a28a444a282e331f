"""The user-study scenarios S1-S5: files in sync with their builder, catalogue well-formed."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.pddl import load_domain, load_problem
from services.scenarios import user_study
from services.scenarios.catalogue import load_catalogue
from services.scenarios.errors import CatalogueError

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"
CATALOGUE = HOUSEHOLD / "scenarios" / "scenarios.toml"


@pytest.fixture(scope="module")
def domain():
    return load_domain(HOUSEHOLD / "domain.pddl")


@pytest.mark.parametrize("name", list(user_study.ROBOT_ROOMS))
def test_problem_file_is_what_the_builder_writes(name):
    path = HOUSEHOLD / "scenarios" / f"{name}.pddl"
    assert path.read_text(encoding="utf-8") == user_study.build(name).to_pddl(), (
        f"{path} is stale: rewrite it with services.scenarios.user_study.write_problems"
    )


def test_catalogue_names_the_five_tasks_in_order():
    assert list(load_catalogue(CATALOGUE)) == list(user_study.ROBOT_ROOMS)


@pytest.mark.parametrize("scenario", load_catalogue(CATALOGUE).values(), ids=lambda s: s.name)
def test_target_goals_name_every_parameter_with_known_objects(domain, scenario):
    problem = load_problem(scenario.problem, domain)
    objects = problem.all_objects()
    for goal in scenario.goals:
        action = domain.actions[goal.action]
        assert [p.name.lstrip("?") for p in action.params] == list(goal.arguments)
        for param in action.params:
            allowed = goal.arguments[param.name.lstrip("?")]
            for obj in allowed or ():
                assert domain.is_subtype(objects[obj], param.type), (scenario.name, obj)


def test_s5_starts_without_red_wine_in_any_balloon_glass(domain):
    scenario = load_catalogue(CATALOGUE)["s5-red-wine-for-friend"]
    state = load_problem(scenario.problem, domain).init
    balloons = [f.args[0] for f in state.facts_of("shaped") if f.args[1] == "balloon"]
    assert balloons and all(state.value("contains", (g,)) != "red-wine" for g in balloons)
    assert [g.action for g in scenario.goals] == ["pour", "give"]


def test_target_goal_accepts_only_listed_objects():
    goal = load_catalogue(CATALOGUE)["s4-red-rose-on-couch-table"].goals[0]
    assert goal.accepts("drop", {"r": "omnirob", "t": "rose2", "f": "couch-table"})
    assert not goal.accepts("drop", {"r": "omnirob", "t": "rose3", "f": "couch-table"})
    assert not goal.accepts("give", {"r": "omnirob", "t": "rose2", "h": "me"})


@pytest.mark.parametrize(
    ("text", "complaint"),
    [
        (
            '[a]\ntitle="t"\nproblem="p"\ncolour=1\ngoals=[{action="x", arguments={}}]',
            r"unknown field `colour` - at `\$\.a\.colour`",
        ),
        (
            '[a]\ntitle="t"\nproblem="p"\ngoals=[]',
            r"length >= 1 - at `\$\.a\.goals` \(value: \[\]\)",
        ),
        (
            '[a]\ntitle="t"\nproblem="p"\ngoals=[{action="x", arguments={y=[]}}]',
            r"at `\$\.a\.goals\[0\]\.arguments\.y",
        ),
        ('[a]\ntitle="t"\ngoals=[{action="x", arguments={}}]', "missing required field `problem`"),
    ],
)
def test_malformed_catalogue_says_where(tmp_path, text, complaint):
    path = tmp_path / "scenarios.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(CatalogueError, match=complaint) as info:
        load_catalogue(path)
    assert str(path) in str(info.value) and "$.a" in str(info.value)
