"""The household generator: the paper's object mix, determinism, and a parseable result."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from services.pddl import load_domain, parse_problem
from services.scenarios import household
from services.scenarios.errors import GeneratorError

DOMAIN = Path(__file__).parents[2] / "domains" / "household" / "domain.pddl"
KINDS = {
    "cup": "cup",
    "glass": "glass",
    "bottle": "bottle",
    "vase": "vase",
    "rose": "flower",
    "tulip": "flower",
    "sunflower": "flower",
}


@pytest.fixture(scope="module")
def domain():
    return load_domain(DOMAIN)


@pytest.mark.parametrize(
    ("n", "expected"),
    [
        (0, {"cup": 0, "glass": 0, "bottle": 0, "vase": 0, "flower": 0}),
        (1, {"cup": 0, "glass": 1, "bottle": 0, "vase": 0, "flower": 0}),
        (10, {"cup": 2, "glass": 3, "bottle": 2, "vase": 1, "flower": 2}),
        (100, {"cup": 15, "glass": 30, "bottle": 20, "vase": 15, "flower": 20}),
        (7, {"cup": 1, "glass": 2, "bottle": 2, "vase": 1, "flower": 1}),
    ],
)
def test_object_counts_follow_the_mix_and_sum_to_n(n, expected):
    assert household.object_counts(n) == expected


@pytest.mark.parametrize("n", range(0, 60))
def test_object_counts_always_sum_to_n(n):
    counts = household.object_counts(n)
    assert sum(counts.values()) == n
    for kind, percent in household.OBJECT_MIX:
        assert abs(counts[kind] - n * percent / 100) < 1


def test_negative_size_is_rejected_with_the_value():
    with pytest.raises(GeneratorError, match="-1"):
        household.generate(-1, seed=0)


@pytest.mark.parametrize("seed", [0, 1, 42])
def test_same_seed_same_text_other_seed_other_text(seed):
    text = household.generate(40, seed).to_pddl()
    assert household.generate(40, seed).to_pddl() == text
    assert household.generate(40, seed + 1000).to_pddl() != text


@pytest.mark.parametrize(("n", "seed"), [(10, 0), (30, 3), (200, 9)])
def test_generated_world_parses_and_has_the_mix(domain, n, seed):
    problem = parse_problem(household.generate(n, seed).to_pddl(), domain, f"gen-{n}-{seed}")
    world_objects = [o for o, t in problem.objects.items() if t in KINDS]
    assert len(world_objects) == n
    kinds = Counter(KINDS[problem.objects[o]] for o in world_objects)
    assert dict(kinds) == {k: c for k, c in household.object_counts(n).items() if c}
    state = problem.init
    furniture = problem.objects_of_type("furniture")
    vases = problem.objects_of_type("vase")
    for obj in world_objects:
        where = state.value("position", (obj,))
        assert where in furniture or (
            problem.objects[obj] in ("rose", "tulip", "sunflower") and where in vases
        )
        if KINDS[problem.objects[obj]] in ("cup", "glass", "bottle"):
            assert state.value("contains", (obj,)) in {*household.DRINKS, household.EMPTY}
        if problem.objects[obj] in ("cup", "vase"):
            assert state.value("colored", (obj,)) in household.COLORS
        if problem.objects[obj] == "glass":
            assert state.value("shaped", (obj,)) in household.SHAPES
        if KINDS[problem.objects[obj]] == "flower":
            assert state.value("colored", (obj,)) in household.FLOWER_COLORS


def test_fixed_context_is_the_papers(domain):
    problem = parse_problem(household.generate(0, 5).to_pddl(), domain, "context")
    state = problem.init
    rooms = {f: state.value("in", (f,)) for f in problem.objects_of_type("furniture")}
    assert rooms == {
        "shelf-left": "pantry",
        "shelf-right": "pantry",
        "bathroom-shelf": "bathroom",
        "dining-table": "kitchen",
        "couch-table": "living-room",
        "flowerbed": "garden",
    }
    assert {s: state.value("aligned", (s,)) for s in ("shelf-left", "shelf-right")} == {
        "shelf-left": "left",
        "shelf-right": "right",
    }
    doors = {tuple(f.args) for f in state.facts_of("connected")}
    assert len(doors) == 8 and all((b, a) in doors for a, b in doors)
    assert problem.objects_of_type("robot") == {"omnirob"}
    assert problem.objects_of_type("human") == {"me", "friend"}
    assert len(problem.objects_of_type("drink")) == 7
    assert len(problem.objects_of_type("shape")) == 4
    assert len(problem.objects_of_type("color")) == 5
    assert state.value("at", ("omnirob",)) == "nowhere"


@pytest.mark.integration
def test_fast_downward_solves_a_sample_goal_on_a_generated_world(domain):
    from services.pddl import PlanOutcome, compile_task, run_fast_downward
    from services.pddl.model import And, Equals, FluentTerm

    problem = parse_problem(household.generate(10, 0).to_pddl(), domain, "gen-10-0")
    # Hand the first glass to the friend in the garden, wherever the robot starts.
    goal = And((Equals(FluentTerm("position", ("glass1",)), "friend"),))
    result = run_fast_downward(compile_task(domain, problem, goal))
    assert result.outcome is PlanOutcome.SOLVED
    assert [s.action for s in result.steps][-1] == "give"
