from __future__ import annotations

import itertools
import math
from pathlib import Path

import msgspec
import pytest

from services.bench.hpn_bench import scene_of
from services.hpn.agent import Execute, Hpn
from services.runtime.config import ConfigError
from services.tableclear.config import load_config
from services.tableclear.generator import SPARE_SLOTS, generate_scene
from services.tableclear.optimum import optimal_cost
from services.tableclear.order import PickOrder, ranked
from services.tableclear.problem import WholePlanner
from services.tableclear.scene import CupPlacement, load_scene, seed_scene
from services.tableclear.simulation import MoveBase, Perturbation, Pick, Place, TableSim
from services.tableclear.strategies import Strategy, run
from services.tableclear.theory import FINEST_LEVEL, TableTheory, clearing_goal
from services.tableclear.world import TableWorld, arm_cost, base_cost


def test_the_seed_scene_has_the_seeds_geometry():
    scene = seed_scene()
    assert scene.table.max_y - scene.table.min_y == pytest.approx(1.85)
    assert scene.table.max_x - scene.table.min_x == pytest.approx(0.74)
    assert scene.table_top_z_m == 0.735
    assert (scene.cup_radius_m, scene.cup_height_m) == (0.048, 0.171)
    assert [(c.x_m, c.y_m) for c in scene.cups] == [(1.0, -0.3), (0.7, -0.1), (0.7, -0.5)]
    tray = scene.tray
    assert ((tray.min_x + tray.max_x) / 2, (tray.min_y + tray.max_y) / 2) == pytest.approx(
        (0.9, 0.5)
    )
    assert (tray.max_x - tray.min_x, tray.max_y - tray.min_y) == pytest.approx((0.66, 0.46))
    assert scene.start_region.max_y == 0.0  # the right half


def test_a_bad_scene_file_names_the_key(tmp_path: Path):
    bad = tmp_path / "scene.toml"
    bad.write_text(
        Path(__file__).parents[2].joinpath("domains/tableclear/seed-scene.toml").read_text()
        + "colour = 1\n"
    )
    with pytest.raises(ConfigError, match="colour"):
        load_scene(bad)


@pytest.mark.parametrize("cups", [5, 10, 20])
def test_generated_scenes_make_the_order_matter(cups: int):
    scene = generate_scene(seed_scene(), cups, seed=1)
    assert scene == generate_scene(seed_scene(), cups, seed=1)
    world = TableWorld.initial(scene)
    assert len(world.cups) == cups
    blocked = [c for c in world.cups if world.grasp_blockers(c)]
    assert len(blocked) >= cups // 3
    assert cups + SPARE_SLOTS <= len(world.slots()) <= max(20, cups + SPARE_SLOTS + 4)
    poses = list(world.cups.values())
    assert all(
        math.dist(a, b) >= 2 * scene.cup_radius_m for a, b in itertools.combinations(poses, 2)
    )


def test_each_pick_order_ranks_by_its_own_measure():
    placements = (
        CupPlacement("a", 0.7, -0.1),
        CupPlacement("b", 0.7, -0.22),
        CupPlacement("c", 1.1, -0.8),
    )
    world = TableWorld.initial(
        msgspec.structs.replace(seed_scene(), cups=placements)
    )  # hand (0.45, 0)
    cups = list(world.cups)
    assert ranked(world, cups, PickOrder.MIN_EE_DISTANCE) == ["a", "b", "c"]
    assert ranked(world, cups, PickOrder.MIN_GOAL_DISTANCE) == ["a", "b", "c"]
    assert ranked(world, cups, PickOrder.MAX_OBJECT_DISTANCE)[0] == "c"  # alone
    assert ranked(world, cups, PickOrder.LARGEST_FREE_AREA)[0] == "c"  # 0.125 m to the edge


def test_the_simulation_refuses_a_blocked_grasp_and_charges_the_motion():
    scene = msgspec.structs.replace(
        seed_scene(), cups=(CupPlacement("back", 1.0, -0.2), CupPlacement("front", 0.7, -0.21))
    )
    sim = TableSim(TableWorld.initial(scene))
    outcome = sim.execute(Pick("back", (1.0, -0.2)))
    assert not outcome.ok and "front block" in outcome.reason
    assert sim.arm_cost == pytest.approx(arm_cost(scene, scene.robot.start_ee_m, (1.0, -0.2)))
    assert sim.execute(Pick("front", (0.7, -0.21))).ok and sim.world.held == "front"
    slot = sim.world.slots()[3]  # y = 0.658: out of reach of the start station (y = 0)
    assert not sim.execute(Place("front", slot)).ok
    assert sim.execute(MoveBase(5)).ok and sim.base_cost == pytest.approx(0.6)
    assert sim.execute(Place("front", slot)).ok and sim.world.on_tray("front")


@pytest.mark.parametrize(
    ("perturbation", "check"),
    [
        (
            Perturbation.CUP_REMOVED,
            lambda before, after: len(after.all_cups()) == len(before.cups) - 1,
        ),
        (Perturbation.CUP_ADDED, lambda before, after: "cup-added" in after.cups),
        (Perturbation.CUP_ON_TRAY, lambda before, after: any(after.on_tray(c) for c in after.cups)),
        (Perturbation.TRAY_MOVED, lambda before, after: after.tray != before.tray),
        (
            Perturbation.CUP_MOVED,
            lambda before, after: (
                after.cups != {k: v for k, v in before.cups.items() if k != "cup2"}
            ),
        ),
    ],
)
def test_perturbations_happen_as_the_first_cup_is_lifted(perturbation, check):
    world = TableWorld.initial(seed_scene())
    sim = TableSim(world, perturbation)
    assert sim.execute(Pick("cup2", world.cups["cup2"])).ok
    assert check(world, sim.world)


def test_the_first_grasp_fails_once():
    world = TableWorld.initial(seed_scene())
    sim = TableSim(world, Perturbation.GRASP_FAILS)
    assert not sim.execute(Pick("cup2", world.cups["cup2"])).ok
    assert sim.execute(Pick("cup2", world.cups["cup2"])).ok


def _brute_force(world: TableWorld) -> float:
    """Every order, every station choice: the cost model of services.tableclear.optimum."""
    scene, slots, stations = world.scene, world.slots(), range(len(world.scene.robot.stations_y_m))
    best = math.inf
    for order in itertools.permutations(sorted(world.cups)):
        if any(set(world.grasp_blockers(c)) - set(order[:i]) for i, c in enumerate(order)):
            continue
        costs = {world.station: 0.0}
        hand = world.ee
        for k, cup in enumerate(order):
            pose, slot = world.cups[cup], slots[k]
            arm = arm_cost(scene, hand, pose) + arm_cost(scene, pose, slot)
            grasp = {
                g: min(c + base_cost(scene, s, g) for s, c in costs.items())
                for g in stations
                if world.reaches(g, pose)
            }
            costs = {
                p: arm + min(c + base_cost(scene, g, p) for g, c in grasp.items())
                for p in stations
                if world.reaches(p, slot)
            }
            hand = slot
        best = min(best, min(costs.values()))
    return best


@pytest.mark.parametrize("seed", [0, 3])
def test_the_optimum_is_the_best_of_every_order(seed: int):
    world = TableWorld.initial(generate_scene(seed_scene(), 5, seed))
    assert optimal_cost(world) == pytest.approx(_brute_force(world))
    assert optimal_cost(world, max_cups=4) is None


def test_the_pick_order_is_chosen_by_configuration(tmp_path: Path):
    assert load_config().pick_order is PickOrder.MIN_EE_DISTANCE
    chosen = tmp_path / "tableclear.toml"
    chosen.write_text('pick_order = "largest_free_area"\n')
    assert load_config(chosen).pick_order is PickOrder.LARGEST_FREE_AREA
    chosen.write_text('pick_order = "nearest"\n')
    with pytest.raises(ConfigError, match="pick_order"):
        load_config(chosen)


@pytest.mark.parametrize("order", list(PickOrder))
@pytest.mark.parametrize("cups", [3, 5])
def test_hpn_clears_the_table_under_every_perturbation(order: PickOrder, cups: int):
    world = TableWorld.initial(scene_of(cups, 0))
    planner = WholePlanner(30)  # not run by HPN: only parses the domain
    for perturbation in Perturbation:
        result = run(Strategy.HPN, world, perturbation, order, planner)
        assert result.success, f"{perturbation.value}: {result.reason}"


def test_the_first_decision_does_the_same_work_whatever_the_number_of_cups():
    work = []
    for cups in (3, 10, 20):
        world = TableWorld.initial(scene_of(cups, 0))
        hpn = Hpn(TableTheory(PickOrder.MIN_EE_DISTANCE), clearing_goal(world), FINEST_LEVEL)
        assert isinstance(hpn.decide(world), Execute)
        top = hpn.tree().layers[0].steps
        assert [step.operator.split("(")[0] for step in top] == ["Place", "Later"]
        assert top[1].operator.count("cup") == cups - 1  # all but the first, deferred
        work.append((hpn.stats.expansions, hpn.stats.plans))
    assert work[0] == work[1] == work[2]
