"""The generated worlds the property tests run over, with their seeds in plain sight."""

from __future__ import annotations

from pathlib import Path

from services.goals import GoalMenu, Vocabulary
from services.pddl import Problem, load_domain, parse_problem
from services.scenarios import household

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"
DOMAIN = load_domain(HOUSEHOLD / "domain.pddl")
VOCABULARY = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", DOMAIN)

# (objects, seed). Menus are checked on all; Fast Downward runs on the small ones only,
# because its translator grounds every pour of every vessel pair (~0.5 s at 10 objects).
MENU_WORLDS = ((10, 0), (20, 1), (30, 2))
PLAN_WORLDS = ((8, 3), (10, 4), (12, 5))
# The search used to confirm plans: greedy with FF proves relaxed-unreachable goals
# unsolvable at the initial state and finds the short plans of this domain quickly.
SEARCH = ("--search", "lazy_greedy([ff()])")


def world(objects: int, seed: int) -> Problem:
    generated = household.generate(objects, seed)
    return parse_problem(generated.to_pddl(), DOMAIN, f"<{generated.name}>")


def session(problem: Problem) -> GoalMenu:
    return GoalMenu(problem, vocabulary=VOCABULARY)
