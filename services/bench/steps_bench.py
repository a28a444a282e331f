"""`refplan bench steps`: menu steps of a simulated user, greedy menus against the optimum.

Generated worlds
    For each seed, ``household.generate(objects, seed)``. The simulated user wants, in
    turn, every *reachable target goal*: an action and one object per parameter its
    effects mention (the others are left to the planner), such that the action has a
    relaxed-reachable instance with those objects. For each target it counts the steps of
    ``services.goals.optimal``: ``greedy_steps`` (the menus as shown, the user taking the
    best entry) and ``optimal_steps`` (the best menu tree for that target). A step is
    one selection: the action, an entry, ``any`` or ``back``.

    Reported: ``goals`` (targets counted), ``greedy_mean_steps``, ``optimal_mean_steps``
    (the exact optimal menu tree: per argument, the one target-blind tree that minimises
    the mean over its candidates, ``tree_goal_steps``; what a menu that does not know the
    target could really show), ``worst_ratio`` (the worst world's greedy mean over its
    optimal-tree mean) and ``worst_world``. For reference also ``oracle_mean_steps`` (the
    best menus for each target separately, ``optimal_steps``: a lower bound no single menu
    reaches) and ``worst_goal`` (the target with the largest greedy/oracle ratio).

User-study scenarios
    For each scenario of ``domains/household/scenarios/scenarios.toml``, the greedy and
    optimal steps of its goals summed. A scenario with several goals (S5: pour, then
    give) is counted goal by goal: after each goal but the last, the world moves on to the
    state reached by Fast Downward's optimal plan (``astar(lmcut())``) for that goal
    with its accepted objects, and the next goal's menu starts there.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

from services.bench.errors import BenchError
from services.bench.goals_child import HOUSEHOLD
from services.goals import GoalMenu, Vocabulary
from services.goals.optimal import Target, greedy_steps, optimal_steps, tree_goal_steps
from services.pddl import (
    Domain,
    PlanOutcome,
    Problem,
    State,
    load_domain,
    load_problem,
    parse_problem,
)
from services.pddl import run_fast_downward as plan
from services.pddl.semantics import successor
from services.scenarios import household
from services.scenarios.catalogue import Scenario, TargetGoal, load_catalogue
from services.world.goal_condition import compile_goal, effect_parameters

DEFAULT_OBJECTS = 10
DEFAULT_SEEDS = (0, 1, 2, 3, 4)
CATALOGUE = HOUSEHOLD / "scenarios" / "scenarios.toml"
PLAN_SEARCH = ("--search", "astar(lmcut())")

Progress = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class TargetSteps:
    target: Target
    greedy: int
    optimal: int
    optimal_tree: int


def reachable_targets(menu: GoalMenu) -> Iterator[Target]:
    """Every reachable target goal of the session's world, in action and object order."""
    for name in menu.actions():
        action = menu.problem.domain.actions[name]
        chosen: list[frozenset[str] | None] = [None] * len(action.params)
        yield from _extend(menu, name, effect_parameters(menu.problem.domain, action), chosen, 0)


def _extend(
    menu: GoalMenu,
    name: str,
    mentioned: frozenset[str],
    chosen: list[frozenset[str] | None],
    index: int,
) -> Iterator[Target]:
    """Targets that keep ``chosen[:index]`` and pick one candidate per later mentioned
    parameter (depth first; ``chosen`` is restored on return)."""
    params = menu.problem.domain.actions[name].params
    if index == len(params):
        yield Target(
            name,
            {
                p.name.lstrip("?"): (chosen[i] if p.name in mentioned else None)
                for i, p in enumerate(params)
            },
        )
        return
    if params[index].name not in mentioned:
        yield from _extend(menu, name, mentioned, chosen, index + 1)
        return
    for obj in sorted(menu.reach.candidates(name, index, chosen)):
        chosen[index] = frozenset({obj})
        yield from _extend(menu, name, mentioned, chosen, index + 1)
    chosen[index] = None


def count_world(menu: GoalMenu) -> list[TargetSteps]:
    """Greedy and optimal steps for every reachable target of the session's world."""
    counts = []
    for target in reachable_targets(menu):
        greedy, best = greedy_steps(menu, target), optimal_steps(menu, target)
        tree = tree_goal_steps(menu, target)
        if greedy.steps is None or best.steps is None or tree.steps is None:
            reason = greedy.reason or best.reason or tree.reason
            raise BenchError(f"reachable target {target} cannot be formulated: {reason}")
        counts.append(TargetSteps(target, greedy.steps, best.steps, tree.steps))
    return counts


def state_after(problem: Problem, state: State, goal: TargetGoal) -> State:
    """The state Fast Downward's optimal plan for ``goal`` (its accepted objects) reaches."""
    action = problem.domain.actions[goal.action]
    sets = [
        sorted(goal.arguments[p.name.lstrip("?")] or problem.objects_of_type(p.type))
        for p in action.params
    ]
    compiled = compile_goal(problem, action, sets)
    result = plan(compiled.task(problem.with_init(state)), search=PLAN_SEARCH)
    if result.outcome is not PlanOutcome.SOLVED:
        raise BenchError(f"no plan for {goal.action} ({result.outcome.value})")
    for step in result.steps:
        state = successor(problem.domain.actions[step.action], step.args, state, problem)
    return state


def scenario_steps(scenario: Scenario, domain: Domain, vocabulary: Vocabulary) -> tuple[int, int]:
    """(greedy, optimal) steps of all the scenario's goals, as the module docstring says."""
    problem = load_problem(scenario.problem, domain)
    state = problem.init
    greedy_total = optimal_total = 0
    for number, goal in enumerate(scenario.goals):
        menu = GoalMenu(problem, state, vocabulary=vocabulary)
        greedy, best = greedy_steps(menu, goal), optimal_steps(menu, goal)
        if greedy.steps is None or best.steps is None:
            raise BenchError(
                f"{scenario.name}: goal {number + 1} ({goal.action}) cannot be formulated: "
                f"{greedy.reason or best.reason}"
            )
        greedy_total += greedy.steps
        optimal_total += best.steps
        if number + 1 < len(scenario.goals):
            state = state_after(problem, state, goal)
    return greedy_total, optimal_total


def run(
    objects: int = DEFAULT_OBJECTS,
    seeds: Sequence[int] = DEFAULT_SEEDS,
    progress: Progress = lambda line: None,
) -> dict[str, object]:
    """The figures of the module docstring."""
    domain = load_domain(HOUSEHOLD / "domain.pddl")
    vocabulary = Vocabulary.load(HOUSEHOLD / "vocabulary.toml", domain)
    counts: list[TargetSteps] = []
    world_ratios: dict[int, float] = {}
    for seed in seeds:
        world = household.generate(objects, seed)
        problem = parse_problem(world.to_pddl(), domain, f"<{world.name}>")
        world_counts = count_world(GoalMenu(problem, vocabulary=vocabulary))
        progress(f"world {objects} objects, seed {seed}: {len(world_counts)} targets")
        counts += world_counts
        if world_counts:
            world_ratios[seed] = sum(c.greedy for c in world_counts) / sum(
                c.optimal_tree for c in world_counts
            )
    if not counts:
        raise BenchError(f"no reachable targets in worlds of {objects} objects")
    worst = max(counts, key=lambda c: (c.greedy / c.optimal, -c.optimal))
    worst_world = max(world_ratios, key=lambda seed: world_ratios[seed])
    scenarios = {}
    for name, scenario in load_catalogue(CATALOGUE).items():
        greedy, best = scenario_steps(scenario, domain, vocabulary)
        progress(f"scenario {name}: greedy {greedy}, optimal {best}")
        scenarios[name] = {"greedy_steps": greedy, "optimal_steps": best}
    return {
        "objects": objects,
        "seeds": list(seeds),
        "goals": len(counts),
        "greedy_mean_steps": sum(c.greedy for c in counts) / len(counts),
        "optimal_mean_steps": sum(c.optimal_tree for c in counts) / len(counts),
        "worst_ratio": world_ratios[worst_world],
        "worst_world": {"objects": objects, "seed": worst_world},
        "oracle_mean_steps": sum(c.optimal for c in counts) / len(counts),
        "worst_goal": {
            "action": worst.target.action,
            "arguments": {
                k: None if v is None else sorted(v) for k, v in worst.target.arguments.items()
            },
            "greedy_steps": worst.greedy,
            "oracle_steps": worst.optimal,
            "ratio": worst.greedy / worst.optimal,
        },
        "scenarios": scenarios,
    }
