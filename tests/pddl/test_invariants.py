"""Invariant synthesis and the mutexes it gives, on small hand-made domains.

Beside the groups each domain must have, a property: along seeded random walks of the
real (ground) semantics, every invariant that holds at the start holds in every state
reached, and no action instance the mutexes rule out is ever applicable.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from services.pddl import Problem, load_domain, load_problem, parse_problem
from services.pddl.invariants import holds_in, synthesise
from services.pddl.model import Fact, Parameter
from services.pddl.mutex import ActionMutexes, action_mutexes, describe, valid_invariants
from services.pddl.semantics import is_applicable, successor
from services.scenarios import household

DATA = Path(__file__).parent / "data"
CORPUS = Path(__file__).parents[1] / "bench" / "corpus"
HOUSEHOLD = Path(__file__).parents[2] / "domains" / "household" / "domain.pddl"


def _load(domain: Path, problem: Path) -> Problem:
    return load_problem(problem, load_domain(domain))


def _blocks() -> Problem:
    return _load(DATA / "blocks-domain.pddl", DATA / "blocks-problem.pddl")


def _corpus(name: str, problem: str = "p01.pddl") -> Problem:
    return _load(CORPUS / name / "domain.pddl", CORPUS / name / problem)


def _household(objects: int = 12, seed: int = 3) -> Problem:
    world = household.generate(objects, seed)
    return parse_problem(world.to_pddl(), load_domain(HOUSEHOLD), f"<{world.name}>")


def test_blocks_has_the_classic_groups() -> None:
    groups = describe(synthesise(_blocks()))
    assert "{clear(X0), holding(X0), on(*, X0)}" in groups
    assert "{holding(X0), on(X0, *), ontable(X0)}" in groups
    assert "{handempty(), holding(*)}" in groups


def test_a_claim_an_action_breaks_is_not_proven() -> None:
    # unstack makes ?y clear without taking anything off the table: no ontable/clear group
    groups = describe(synthesise(_blocks()))
    assert not any("clear" in g and "ontable" in g for g in groups)
    # put-down adds clear and ontable together: they are no group of one instance
    assert "{clear(X0), ontable(X0)}" not in groups


def test_blocks_mutexes_separate_a_block_from_itself() -> None:
    problem = _blocks()
    mutexes = action_mutexes(problem, valid_invariants(problem, problem.init))
    assert [frozenset(p) for p in mutexes["stack"].separations] == [frozenset({"?x", "?y"})]
    assert [frozenset(p) for p in mutexes["unstack"].separations] == [frozenset({"?x", "?y"})]
    assert mutexes["pick-up"].separations == () and not mutexes["pick-up"].impossible


def test_an_invariant_the_state_breaks_is_not_used() -> None:
    problem = _blocks()
    broken = problem.init.with_facts([Fact("holding", ("a",))])  # held and clear at once
    groups = {str(i) for i in synthesise(problem)}
    valid = {str(i) for i in valid_invariants(problem, broken)}
    assert "{clear(X0), holding(X0), on(*, X0)}" in groups - valid


def test_object_fluents_are_groups_of_their_values() -> None:
    problem = _household()
    groups = describe(synthesise(problem))
    assert "{contains(X0, *)}" in groups and "{position(X0, *)}" in groups
    mutexes = action_mutexes(problem, valid_invariants(problem, problem.init))
    assert [frozenset(p) for p in mutexes["pour"].separations] == [frozenset({"?from", "?to"})]
    for name in ("drop", "give", "grasp", "arrange", "pick", "drink", "approach", "move"):
        assert mutexes[name].separations == () and not mutexes[name].impossible, name


@pytest.mark.parametrize(
    "problem",
    [
        pytest.param(_blocks, id="blocks"),
        pytest.param(lambda: _corpus("stacking", "p02.pddl"), id="stacking"),
        pytest.param(lambda: _corpus("towers", "p02.pddl"), id="towers"),
        pytest.param(lambda: _corpus("jugs"), id="jugs"),
        pytest.param(lambda: _household(6, 1), id="household"),
    ],
)
def test_invariants_and_mutexes_hold_along_random_walks(problem: Callable[[], Problem]) -> None:
    task = problem()
    domain = task.domain
    invariants = valid_invariants(task, task.init)
    mutexes = action_mutexes(task, invariants)
    assert invariants
    rng = random.Random(7)
    ruled_out = 0
    for _walk in range(6):
        state = task.init
        for _step in range(25):
            applicable = []
            for action in domain.actions.values():
                domains = [sorted(task.objects_of_type(p.type)) for p in action.params]
                for args in itertools.product(*domains):
                    excluded = _excluded(action.params, args, mutexes[action.name])
                    ok = is_applicable(action, args, state, task)
                    assert not (excluded and ok), (action.name, args, sorted(map(str, state)))
                    ruled_out += excluded
                    if ok:
                        applicable.append((action, args))
            if not applicable:
                break
            action, args = rng.choice(applicable)
            state = successor(action, args, state, task)
            for invariant in invariants:
                assert holds_in(invariant, state), (str(invariant), action.name, args)
    assert ruled_out > 0


def _excluded(params: Sequence[Parameter], args: Sequence[str], found: ActionMutexes) -> bool:
    if found.impossible:
        return True
    value = {p.name: a for p, a in zip(params, args, strict=True)}
    return any(value.get(x, x) == value.get(y, y) for x, y in found.separations)
