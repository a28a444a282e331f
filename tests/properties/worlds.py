"""The generated worlds the property tests run over, with their seeds in plain sight."""

from __future__ import annotations

import random
from pathlib import Path

from services.goals import GoalMenu, Vocabulary
from services.pddl import Fact, Problem, State, load_domain, parse_problem
from services.scenarios import household

HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household"
DOMAIN = load_domain(HOUSEHOLD / "domain.pddl")
VOCABULARY = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", DOMAIN)

# (objects, seed). Menus are checked on all; Fast Downward runs on the small ones only,
# because its translator grounds every pour of every vessel pair (~0.5 s at 10 objects).
MENU_WORLDS = ((10, 0), (20, 1), (30, 2))
# (objects, seed): worlds rearranged by :func:`disturbed_state`, so menus are also checked
# with things in the gripper, in people's hands, in other vases and refilled.
MOVED_WORLDS = ((10, 6), (20, 7), (30, 8))
PLAN_WORLDS = ((8, 3), (10, 4))
# (objects, seed) of small worlds planned in after :func:`disturbed_state`.
DISTURBED_PLAN_WORLDS = ((10, 9),)
# The search used to confirm plans: greedy with FF proves relaxed-unreachable goals
# unsolvable at the initial state and finds the short plans of this domain quickly.
SEARCH = ("--search", "lazy_greedy([ff()])")


def world(objects: int, seed: int) -> Problem:
    generated = household.generate(objects, seed)
    return parse_problem(generated.to_pddl(), DOMAIN, f"<{generated.name}>")


def session(problem: Problem, state: State | None = None) -> GoalMenu:
    return GoalMenu(problem, state, vocabulary=VOCABULARY)


def disturbed_state(problem: Problem, rng: random.Random) -> State:
    """The initial state after someone rearranged the household, as the KB would report
    it: the robot in a random room (at one of its bases or ``nowhere``); each thing moved
    with probability 1/2 to a random furniture, a human or (flowers) a vase; with
    probability 1/2 one thing in the robot's gripper; each vessel refilled with
    probability 1/3 (a drink or ``empty``)."""
    state = problem.init
    robot = household.ROBOT
    room = rng.choice(household.ROOMS)
    here = sorted(b for b in problem.objects_of_type("base") if state.value("in", (b,)) == room)
    state = state.set_value("in", (robot,), room)
    at = rng.choice([*(b for b in here if b != robot), household.NOWHERE])
    state = state.set_value("at", (robot,), at)
    places = sorted(problem.objects_of_type("furniture") | problem.objects_of_type("human"))
    vases = sorted(problem.objects_of_type("vase"))
    things = sorted(problem.objects_of_type("transportable"))
    for thing in things:
        if rng.random() < 0.5:
            flower = problem.domain.is_subtype(problem.type_of(thing), "flower")
            state = state.set_value(
                "position", (thing,), rng.choice(places + vases if flower and vases else places)
            )
    if things and rng.random() < 0.5:
        state = state.set_value("position", (rng.choice(things),), robot)
        state = state.without_facts([Fact("arm-empty", (robot,))])
    for vessel in sorted(problem.objects_of_type("vessel")):
        if rng.random() < 1 / 3:
            content = rng.choice([*household.DRINKS, household.EMPTY])
            state = state.set_value("contains", (vessel,), content)
    return state
