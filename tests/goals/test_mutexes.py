"""The menus never offer an action instance whose facts cannot hold together.

Each case is a pattern the delete relaxation alone lets through (relaxed reachability
offers it), on the project's own small domains: the menus' reachability must not.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from services.goals import EntryKind, GoalMenu
from services.goals.mutexes import EXACT_SET_LIMIT, MutexReachability
from services.goals.reachability import relaxed
from services.pddl import Problem, load_domain, load_problem, parse_domain, parse_problem
from services.pddl.mutex import state_mutexes
from services.pddl.reachability import relaxed_reachability
from services.scenarios import household

TESTS = Path(__file__).parents[1]
CORPUS = TESTS / "bench" / "corpus"
HOUSEHOLD = TESTS.parent / "domains" / "household" / "domain.pddl"


def _corpus(name: str, problem: str = "p01.pddl") -> Problem:
    return load_problem(CORPUS / name / problem, load_domain(CORPUS / name / "domain.pddl"))


def _blocks() -> Problem:
    data = TESTS / "pddl" / "data"
    return load_problem(data / "blocks-problem.pddl", load_domain(data / "blocks-domain.pddl"))


def _household(objects: int = 40, seed: int = 0) -> Problem:
    world = household.generate(objects, seed)
    return parse_problem(world.to_pddl(), load_domain(HOUSEHOLD), f"<{world.name}>")


def _one(*names: str) -> list[frozenset[str] | None]:
    return [frozenset({n}) for n in names]


@pytest.mark.parametrize(
    ("load", "action", "args"),
    [
        (_blocks, "stack", ("a", "a")),  # holding a while a is clear
        (_blocks, "unstack", ("b", "b")),
        (lambda: _corpus("stacking"), "put-on", ("t1", "t1")),
        (lambda: _corpus("stacking"), "lift-off", ("t2", "t2")),
        (lambda: _corpus("jugs"), "decant", ("j1", "j1", "water")),  # into itself
        (lambda: _corpus("towers", "p02.pddl"), "shift", ("r1", "left", "left")),
    ],
)
def test_an_instance_the_relaxation_offers_is_pruned(
    load: Callable[[], Problem], action: str, args: Sequence[str]
) -> None:
    problem = load()
    plain = relaxed_reachability(problem, problem.init)
    menus = relaxed(problem, problem.init)
    assert plain.has_instance(action, _one(*args))
    assert not menus.has_instance(action, _one(*args))
    assert menus.instance_count(action, _one(*args)) == 0


def test_a_later_argument_never_repeats_a_chosen_one() -> None:
    problem = _blocks()
    menus = relaxed(problem, problem.init)
    for block in ("a", "b", "c"):
        assert block not in menus.candidates("stack", 1, [frozenset({block}), None])
        assert block not in menus.candidates("stack", 0, [None, frozenset({block})])


def test_household_never_pours_a_vessel_into_itself() -> None:
    problem = _household()
    plain = relaxed_reachability(problem, problem.init)
    menus = relaxed(problem, problem.init)
    vessels = sorted(problem.objects_of_type("vessel"))
    pourable = [
        v
        for v in vessels
        if plain.has_instance("pour", [None, frozenset({v}), frozenset({v}), None, None])
    ]
    assert pourable, "the relaxation alone lets a vessel be poured into itself"
    for vessel in pourable:
        chosen = [None, frozenset({vessel}), None, None, None]
        assert vessel not in menus.candidates("pour", 2, chosen)
        assert not menus.has_instance(
            "pour", [None, frozenset({vessel}), frozenset({vessel}), None, None]
        )


def test_a_small_chosen_set_is_pruned_exactly() -> None:
    problem = _corpus("jugs")
    menus = relaxed(problem, problem.init)
    # j1 is the only jug with water: decanting from {j1, j2} into j1 needs j2 -> j1,
    # which is fine only if j2 could hold a liquid; into itself never.
    into = menus.candidates("decant", 1, [frozenset({"j1"}), None, None])
    assert "j1" not in into and into
    both = menus.candidates("decant", 1, [frozenset({"j1", "j2"}), None, None])
    plain = relaxed_reachability(problem, problem.init).candidates(
        "decant", 1, [frozenset({"j1", "j2"}), None, None]
    )
    assert both <= plain
    for jug in both:
        assert menus.has_instance("decant", [frozenset({"j1", "j2"}), frozenset({jug}), None])
    assert EXACT_SET_LIMIT >= 2  # the sets above are checked value by value


def _offered_goals(problem: Problem) -> set[tuple[str, tuple[tuple[str, ...], ...]]]:
    """Every complete goal of the menus, by every path of action, refine and other."""
    offered = set()
    paths: list[list[str]] = [[]]
    while paths:
        path = paths.pop()
        session = GoalMenu(problem, reachability=relaxed)
        for label in path:
            session.choose(label)
        if session.is_complete:
            goal = session.goal()
            offered.add((goal.action, tuple(a.objects for a in goal.arguments)))
            continue
        for entry in session.menu.entries:
            if entry.kind in (EntryKind.ACTION, EntryKind.REFINE, EntryKind.OTHER):
                paths.append([*path, entry.label])
    return offered


def test_no_complete_goal_of_the_menus_stacks_a_tile_on_itself() -> None:
    offered = _offered_goals(_corpus("stacking", "p02.pddl"))
    assert {action for action, _ in offered} == {"lift", "lower", "put-on", "lift-off"}
    for action, (first, second) in ((a, o) for a, o in offered if a in ("put-on", "lift-off")):
        assert not (len(first) == len(second) == 1 and first == second), (action, first)


def test_an_action_whose_precondition_breaks_an_invariant_is_never_offered() -> None:
    text = (CORPUS / "stacking" / "domain.pddl").read_text(encoding="utf-8")
    juggle = """
  (:action juggle
    :parameters (?x - tile)
    :precondition (and (gripping ?x) (gripper-free))
    :effect (on-floor ?x))"""
    domain = parse_domain(text.rstrip()[:-1] + juggle + ")", "<stacking+juggle>")
    problem = load_problem(CORPUS / "stacking" / "p01.pddl", domain)
    assert state_mutexes(problem, problem.init)["juggle"].impossible
    assert relaxed_reachability(problem, problem.init).has_instance("juggle", [None])
    reach = relaxed(problem, problem.init)
    assert isinstance(reach, MutexReachability)
    assert not reach.has_instance("juggle", [None])
    assert reach.candidates("juggle", 0, [None]) == frozenset()
    assert "juggle" not in GoalMenu(problem, reachability=relaxed).actions()


def test_no_household_action_is_offered_with_one_object_in_two_places() -> None:
    """Every action, every two parameters whose types share objects: never the same one."""
    problem = _household(30, 2)
    menus = relaxed(problem, problem.init)
    checked = 0
    for action in problem.domain.actions.values():
        count = len(action.params)
        for i, j in itertools.combinations(range(count), 2):
            shared = problem.objects_of_type(action.params[i].type) & problem.objects_of_type(
                action.params[j].type
            )
            for obj in sorted(shared):
                chosen: list[frozenset[str] | None] = [None] * count
                chosen[i] = chosen[j] = frozenset({obj})
                assert not menus.has_instance(action.name, chosen), (action.name, i, j, obj)
                checked += 1
    assert checked > 0
