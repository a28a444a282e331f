"""Goal sentences: the vocabulary's action templates make the menu's title read as an
instruction, for partial goals too; an optional part drops only when nothing was chosen."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from services.goals import GoalMenu, Vocabulary
from services.goals.sentences import ActionTemplate, TemplateError
from services.pddl import Domain, Problem, load_domain, load_problem, parse_problem
from tests.goals.conftest import MINI_PROBLEM, MINI_VOCABULARY

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"
DROP = "[have {0} ]put {1} on {2}"


def test_an_optional_part_drops_when_every_argument_in_it_is_quiet() -> None:
    template = ActionTemplate.parse(DROP, arity=3)
    words = ["the robot", "the cup", "the table"]
    assert template.say(words, quiet={0}) == "put the cup on the table"
    assert template.say(words, quiet=set()) == "have the robot put the cup on the table"
    assert template.arguments == {0, 1, 2}
    both = ActionTemplate.parse("pour {2}[ from {0} with {1}]")
    assert both.say(["a", "b", "c"], quiet={0}) == "pour c from a with b"  # {1} was chosen
    assert both.say(["a", "b", "c"], quiet={0, 1}) == "pour c"
    # Unchecked against a domain, a placeholder past the arguments stays as written.
    assert ActionTemplate.parse("put {1} on {5}").say(["r", "cup"], quiet=()) == "put cup on {5}"


@pytest.mark.parametrize(
    ("source", "message"),
    [
        ("put {1} on {3}", "{0} to {2}"),
        ("put {1}] on {2}", "unmatched"),
        ("[a [{0}]] {1}", "do not nest"),
        ("[now ]put {1}", "names no argument"),
    ],
)
def test_a_template_that_cannot_be_read_says_why(source: str, message: str) -> None:
    with pytest.raises(TemplateError, match=message.replace("{", r"\{").replace("[", r"\[")):
        ActionTemplate.parse(source, arity=3)


@pytest.fixture(scope="module")
def household() -> tuple[Domain, Vocabulary]:
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    return domain, Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)


def test_the_fetch_goal_reads_as_an_instruction_at_every_step(
    household: tuple[Domain, Vocabulary],
) -> None:
    domain, vocabulary = household
    problem = load_problem(HOUSEHOLD / "problems" / "fetch-cup.pddl", domain)
    menu = GoalMenu(problem, vocabulary=vocabulary)
    assert menu.menu.title == "what should the robot do?"
    menu.choose("drop")  # the only robot and the only cup: filled without asking
    assert menu.menu.title == "put the cup on a furniture"
    assert menu.menu.formula.startswith("drop(")  # the formula keeps every argument
    menu.choose("the dining table")
    assert menu.menu.title == "put the cup on the dining table" and menu.is_complete
    menu.back()
    menu.back()
    menu.choose("grasp")  # where the robot stands is left to the planner: not said
    assert menu.menu.title == "pick up the cup"


def mini(robots: str, extra_init: str = "") -> Problem:
    text = MINI_PROBLEM.read_text(encoding="utf-8")
    text = text.replace("robby - robot", f"{robots} - robot")
    return parse_problem(text.replace("(:init", f"(:init {extra_init}"), load_mini_domain())


def load_mini_domain() -> Domain:
    return load_domain(MINI_PROBLEM.parent / "mini-domain.pddl")


def mini_vocabulary(domain: Domain) -> Vocabulary:
    data = tomllib.loads(MINI_VOCABULARY.read_text(encoding="utf-8"))
    data["actions"] = {"drop": DROP}
    data["objects"]["robo2"] = {"words": "the other robot"}
    return Vocabulary.from_mapping(data, str(MINI_VOCABULARY), domain)


def test_with_two_robots_the_chosen_one_is_said() -> None:
    domain = load_mini_domain()
    vocabulary = mini_vocabulary(domain)
    one = GoalMenu(mini("robby"), vocabulary=vocabulary)
    one.choose("drop")
    assert one.menu.title == "put a transportable on a furniture"  # one robot: not said
    two = GoalMenu(
        mini(
            "robby robo2",
            "(arm-empty robo2) (= (in robo2) pantry) (= (at robo2) shelf)",
        ),
        vocabulary=vocabulary,
    )
    two.choose("drop")
    assert two.menu.title == "have a robot put a transportable on a furniture"  # to choose
    two.choose("the other robot")
    assert two.menu.title == "have the other robot put a transportable on a furniture"


def test_an_action_without_a_template_keeps_the_listing(vocabulary: Vocabulary) -> None:
    menu = GoalMenu(mini("robby"), vocabulary=vocabulary)
    menu.choose("grasp")
    assert menu.menu.title == "grasp: the robot; a transportable; some furniture"
