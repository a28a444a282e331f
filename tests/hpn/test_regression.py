from __future__ import annotations

import itertools

import pytest

from services.hpn.regression import NoPlan, Plan, Regression
from services.tableclear.order import PickOrder
from services.tableclear.scene import CupPlacement, seed_scene
from services.tableclear.theory import TableTheory, clearing_goal
from services.tableclear.world import TableWorld
from tests.hpn.keyring import HAS_KEY, Rooms, at, is_open

EDGES = {("a", "b"): 1.0, ("b", "g"): 1.0, ("a", "c"): 0.5, ("c", "g"): 2.0, ("a", "g"): 3.0}


def cheapest_path(edges: dict[tuple[str, str], float], start: str, goal: str) -> float:
    rooms = sorted({room for edge in edges for room in edge} - {start, goal})
    best = edges.get((start, goal), float("inf"))
    for length in range(1, len(rooms) + 1):
        for middle in itertools.permutations(rooms, length):
            path = (start, *middle, goal)
            if all(step in edges for step in itertools.pairwise(path)):
                best = min(best, sum(edges[step] for step in itertools.pairwise(path)))
    return best


def test_a_star_finds_the_cheapest_regression_at_level_0():
    theory = Rooms(EDGES)
    plan = Regression(theory, frozenset({at("a")}), 0).plan(frozenset({at("g")}))
    assert isinstance(plan, Plan)
    assert plan.cost == pytest.approx(cheapest_path(EDGES, "a", "g")) == 2.0
    assert [str(step.operator) for step in plan.steps] == ["Move(a, b)", "Move(b, g)"]


def test_postponed_preconditions_are_assumed_at_level_0_and_planned_at_level_1():
    theory = Rooms({("a", "g"): 1.0})
    world = frozenset({at("a"), HAS_KEY})
    abstract = Regression(theory, world, 0).plan(frozenset({at("g")}))
    assert isinstance(abstract, Plan)
    assert [str(s.operator) for s in abstract.steps] == ["Move(a, g)"]
    assert not abstract.steps[0].operator.concrete_at(0)
    assert is_open("g") not in abstract.steps[0].before  # postponed: not a subgoal yet
    concrete = Regression(theory, world, 1).plan(abstract.steps[0].after)
    assert isinstance(concrete, Plan)
    assert [str(s.operator) for s in concrete.steps] == ["Unlock(g)", "Move(a, g)"]
    assert all(s.operator.concrete_at(1) for s in concrete.steps)


def test_pre_images_chain_from_the_world_now_to_the_goal():
    world = TableWorld.initial(seed_scene())
    theory = TableTheory(PickOrder.MIN_EE_DISTANCE)
    goal = clearing_goal(world)
    plan = Regression(theory, world, 0).plan(goal)
    assert isinstance(plan, Plan)
    # The first cup placed, the other two deferred: the top plan stays two steps long.
    assert [s.operator.name for s in plan.steps] == ["Place", "Later"]
    cups = [plan.steps[0].operator.args[0], *plan.steps[1].operator.args]
    assert sorted(cups) == ["cup1", "cup2", "cup3"]
    assert all(theory.holds(world, f) for f in plan.steps[0].before)
    assert plan.steps[-1].after == goal
    for earlier, later in itertools.pairwise(plan.steps):
        assert earlier.after == later.before


def test_the_abstract_plan_moves_a_blocking_cup_first_whatever_the_pick_order():
    # cup-back stands right behind cup-front: its grasp corridor is not clear.
    scene = seed_scene()
    cups = (CupPlacement("cup-back", 1.0, -0.4), CupPlacement("cup-front", 0.7, -0.41))
    world = TableWorld.initial(
        scene.__class__(**{**{f: getattr(scene, f) for f in scene.__struct_fields__}, "cups": cups})
    )
    assert world.grasp_blockers("cup-back") == ("cup-front",)
    for order in PickOrder:
        plan = Regression(TableTheory(order), world, 0).plan(clearing_goal(world))
        assert isinstance(plan, Plan)
        assert [s.operator.args[0] for s in plan.steps] == ["cup-front", "cup-back"]


def test_an_unreachable_goal_is_no_plan_with_the_reason():
    theory = Rooms({("a", "b"): 1.0})
    result = Regression(theory, frozenset({at("a")}), 0).plan(frozenset({at("g")}))
    assert isinstance(result, NoPlan)
    assert "At()=g" in result.reason
