"""Step counts on the mini household, checked by hand (see test_partitions' table).

Greedy first menu for grasp's ?t: contains (water {cup1, cup3}, juice {bottle1, cup2},
other {rose}); below juice the type splits bottle1 from cup2, below water the position.
"""

from __future__ import annotations

import pytest

from services.goals import GoalMenu
from services.goals.optimal import (
    Target,
    argument_steps,
    greedy_steps,
    mean_tree_steps,
    optimal_steps,
    tree_goal_steps,
    tree_steps,
)


def grasp(thing: list[str] | None) -> Target:
    return Target("grasp", {"r": ["robby"], "t": thing, "b": None})


@pytest.mark.parametrize(
    ("thing", "greedy", "optimal"),
    [
        (["rose"], 2, 2),  # action, other
        (["cup1"], 3, 3),  # action, water, table: no single partition isolates cup1
        (["bottle1"], 3, 2),  # greedy: juice then bottle; best: the type partition at once
        (["cup1", "cup3"], 3, 3),  # action, water, any
        (None, 2, 2),  # action, any
    ],
)
def test_goal_steps_by_hand(
    session: GoalMenu, thing: list[str] | None, greedy: int, optimal: int
) -> None:
    assert greedy_steps(session, grasp(thing)).steps == greedy
    assert optimal_steps(session, grasp(thing)).steps == optimal


def test_steps_per_parameter(session: GoalMenu) -> None:
    count = greedy_steps(session, grasp(["bottle1"]))
    assert count.per_parameter == (("r", 0), ("t", 2), ("b", 0))


def test_greedy_count_is_what_the_menu_takes(session: GoalMenu) -> None:
    session.choose("grasp")
    session.choose("with juice")
    session.choose("bottle")
    assert session.is_complete  # 3 selections, as greedy_steps says for bottle1


def test_unreachable_targets(session: GoalMenu) -> None:
    assert greedy_steps(session, grasp(["table"])).steps is None
    assert not optimal_steps(session, Target("fly", {})).reachable
    assert "unknown action" in optimal_steps(session, Target("fly", {})).reason


def test_argument_search_returns_the_final_set(session: GoalMenu) -> None:
    world = session.world
    found = argument_steps(
        session.partitioner,
        world.of_type("transportable").mask,
        world.objects(["cup2"]).mask,
        greedy=True,
    )
    assert found is not None
    steps, final = found
    assert steps == 2 and world.wrap(final).names() == ("cup2",)


def test_mean_tree_steps_by_hand(session: GoalMenu) -> None:
    # Greedy tree depths: bottle1 2, cup2 2, cup1 2, cup3 2, rose 1: mean 9/5. No tree
    # does better (first by type: 10/5; by position: 10/5; by colour: 10/5).
    things = session.world.of_type("transportable").mask
    assert mean_tree_steps(session.partitioner, things, greedy=True) == pytest.approx(1.8)
    assert mean_tree_steps(session.partitioner, things, greedy=False) == pytest.approx(1.8)


def test_optimal_tree_never_loses_to_greedy(session: GoalMenu) -> None:
    world = session.world
    for names in (
        ["cup1", "cup2", "cup3"],
        ["bottle1", "cup1", "rose"],
        ["bottle1", "cup1", "cup2", "cup3", "rose"],
    ):
        mask = world.objects(names).mask
        assert mean_tree_steps(session.partitioner, mask, greedy=False) <= mean_tree_steps(
            session.partitioner, mask, greedy=True
        )


def test_tree_depths_per_target(session: GoalMenu) -> None:
    things = session.world.of_type("transportable").mask
    tree = tree_steps(session.partitioner, things, greedy=True)
    assert tree.depths == {"bottle1": 2, "cup1": 2, "cup2": 2, "cup3": 2, "rose": 1}
    assert tree.mean == pytest.approx(sum(tree.depths.values()) / 5)


def test_tree_goal_steps_follow_one_tree_for_all_targets(session: GoalMenu) -> None:
    # The mean-optimal tree over grasp's things is the greedy one here (mean 1.8), so
    # bottle1 costs 2 refinements in it, while the per-target optimum needs only 1.
    target = grasp(["bottle1"])
    assert tree_goal_steps(session, target).steps == 3
    assert tree_goal_steps(session, target, greedy=True).steps == 3
    assert optimal_steps(session, target).steps == 2
    assert tree_goal_steps(session, grasp(None)).steps == 2  # action, any
    assert tree_goal_steps(session, grasp(["table"])).steps is None
