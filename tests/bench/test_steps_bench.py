"""`bench steps`: the targets it enumerates and the figures it derives from them."""

from __future__ import annotations

import itertools

import pytest

from services.bench import steps_bench
from services.goals import GoalMenu
from services.goals.goal import effect_parameters
from tests.properties.worlds import VOCABULARY, world


@pytest.mark.parametrize(("objects", "seed"), [(3, 0), (5, 7)])
def test_targets_are_exactly_the_reachable_effect_bindings(objects, seed):
    problem = world(objects, seed)
    menu = GoalMenu(problem, vocabulary=VOCABULARY)
    found = {
        (t.action, tuple(sorted((k, tuple(sorted(v or ()))) for k, v in t.arguments.items())))
        for t in steps_bench.reachable_targets(menu)
    }
    expected = set()
    for name in menu.actions():
        action = problem.domain.actions[name]
        mentioned = effect_parameters(problem.domain, action)
        pools = [
            sorted(problem.objects_of_type(p.type)) if p.name in mentioned else [None]
            for p in action.params
        ]
        for combo in itertools.product(*pools):
            chosen = [None if o is None else frozenset({o}) for o in combo]
            if menu.reach.has_instance(name, chosen):
                expected.add(
                    (
                        name,
                        tuple(
                            sorted(
                                (p.name.lstrip("?"), () if o is None else (o,))
                                for p, o in zip(action.params, combo, strict=True)
                            )
                        ),
                    )
                )
    assert found == expected


def test_the_oracle_never_exceeds_greedy_or_the_optimal_tree():
    menu = GoalMenu(world(6, 2), vocabulary=VOCABULARY)
    counts = steps_bench.count_world(menu)
    assert counts and all(1 <= c.optimal <= c.greedy for c in counts)
    # The oracle may specialise its menus to the target; one fixed tree cannot beat it.
    assert all(c.optimal <= c.optimal_tree for c in counts)


@pytest.mark.integration
def test_figures_summarise_the_counted_targets():
    result = steps_bench.run(objects=4, seeds=(0, 1))
    assert result["goals"] > 0
    assert 1 <= result["oracle_mean_steps"] <= result["optimal_mean_steps"]
    assert result["optimal_mean_steps"] <= result["greedy_mean_steps"]
    assert result["worst_ratio"] >= 1 and result["worst_world"]["seed"] in (0, 1)
    worst = result["worst_goal"]
    assert worst["ratio"] == worst["greedy_steps"] / worst["oracle_steps"] >= 1
    assert set(result["scenarios"]) == {
        "s1-move-to-garden",
        "s2-drink-beer",
        "s3-arrange-red-flower",
        "s4-red-rose-on-couch-table",
        "s5-red-wine-for-friend",
    }
