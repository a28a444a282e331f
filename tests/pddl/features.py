"""The feature corpus: small domains written for this project, one per language feature
(``tests/pddl/data/features/NAME-domain.pddl`` with ``NAME-problem.pddl``), and the
replay of a plan in refplan's own semantics."""

from __future__ import annotations

from collections.abc import Iterable

from services.pddl import GroundStep, Problem, State, load_domain, load_problem
from services.pddl.semantics import holds, successor
from tests.pddl.conftest import DATA

FEATURES = DATA / "features"
NAMES = sorted(p.name.removesuffix("-domain.pddl") for p in FEATURES.glob("*-domain.pddl"))


def load(name: str) -> Problem:
    domain = load_domain(FEATURES / f"{name}-domain.pddl")
    return load_problem(FEATURES / f"{name}-problem.pddl", domain)


def replay(problem: Problem, steps: Iterable[GroundStep]) -> State:
    """The state after the steps from the initial state; each must be applicable."""
    state = problem.init
    for step in steps:
        state = successor(problem.domain.actions[step.action], step.args, state, problem)
    return state


def reaches_goal(problem: Problem, steps: Iterable[GroundStep]) -> bool:
    assert problem.goal is not None
    return holds(problem.goal, replay(problem, steps), problem)
