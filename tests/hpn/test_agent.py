from __future__ import annotations

from services.cli.render import tree_text
from services.hpn.agent import Done, Execute, Hpn, Stuck
from services.tableclear.order import PickOrder
from services.tableclear.scene import seed_scene
from services.tableclear.simulation import TableSim
from services.tableclear.strategies import hpn_primitive
from services.tableclear.theory import FINEST_LEVEL, TableTheory, clearing_goal
from services.tableclear.world import TableWorld
from tests.hpn.keyring import HAS_KEY, NO_KEY, Rooms, at


def _table_hpn(world: TableWorld) -> Hpn[TableWorld]:
    return Hpn(TableTheory(PickOrder.MIN_EE_DISTANCE), clearing_goal(world), FINEST_LEVEL)


def test_the_first_primitive_runs_once_concrete_with_the_tree_three_levels_deep():
    world = TableWorld.initial(seed_scene())
    hpn = _table_hpn(world)
    decision = hpn.decide(world)
    assert isinstance(decision, Execute)
    tree = hpn.tree()
    assert [layer.level for layer in tree.layers] == [0, 1, 2]
    # The top layer commits to the first cup and defers the other two.
    place, later = tree.layers[0].steps
    assert place.operator.startswith("Place(") and not place.concrete
    assert later.operator.startswith("Later(") and later.deferred and later.concrete
    assert tree.layers[2].steps[tree.layers[2].current].concrete
    assert "level 2" in tree_text(tree)


def test_hpn_clears_the_seed_table_in_the_simulation():
    sim = TableSim(TableWorld.initial(seed_scene()))
    hpn = _table_hpn(sim.world)
    for _ in range(50):
        decision = hpn.decide(sim.world)
        if not isinstance(decision, Execute):
            break
        assert sim.execute(hpn_primitive(sim.world, decision.operator)).ok
        hpn.executed(decision.operator)
    assert isinstance(decision, Done)
    assert sim.world.cleared()
    assert hpn.stats.replans == {}


def test_a_cup_someone_else_put_on_the_tray_is_skipped_without_replanning():
    world = TableWorld.initial(seed_scene())
    hpn = _table_hpn(world)
    first = hpn.decide(world)
    assert isinstance(first, Execute)
    top = [step.operator.split("(")[1].split(",")[0] for step in hpn.tree().layers[0].steps]
    later = top[1]
    slot = world.next_slot()
    assert slot is not None
    moved = world.with_changes(cups={**world.cups, later: world.slots()[slot]})
    decision = hpn.decide(moved)
    assert isinstance(decision, Execute)
    assert hpn.stats.replans == {}
    assert hpn.tree().layers[0].current == 0  # still on the first cup; the second is done
    # ...and the rest, planned once the first cup is away, never takes the second again.
    sim = TableSim(moved)
    executed = [decision.operator]
    while isinstance(decision, Execute):
        assert sim.execute(hpn_primitive(sim.world, decision.operator)).ok
        hpn.executed(decision.operator)
        decision = hpn.decide(sim.world)
        executed += [decision.operator] if isinstance(decision, Execute) else []
    assert isinstance(decision, Done) and sim.world.cleared()
    assert all(later not in operator.args for operator in executed)
    assert hpn.stats.replans == {}


def test_only_the_lowest_failing_layer_is_replanned():
    world = TableWorld.initial(seed_scene())
    hpn = _table_hpn(world)
    first = hpn.decide(world)
    assert isinstance(first, Execute) and first.operator.name == "Pick"
    cup = first.operator.args[0]
    # The cup slides out of the arm's reach but stays graspable: level 2 (reach) fails,
    # levels 0 and 1 (what goes where, in which order) still hold.
    slid = world.with_changes(cups={**world.cups, cup: (0.62, -0.75)})
    assert not world.reaches(world.station, (0.62, -0.75)) and not slid.grasp_blockers(cup)
    decision = hpn.decide(slid)
    assert hpn.stats.replans == {2: 1}
    assert isinstance(decision, Execute) and decision.operator.name == "MoveBase"


def test_the_same_subgoal_replanned_with_no_action_goes_back_to_the_top():
    theory = Rooms({("a", "g"): 1.0})
    with_key, without_key = frozenset({at("a"), HAS_KEY}), frozenset({at("a"), NO_KEY})
    hpn = Hpn(theory, frozenset({at("g")}), finest_level=1)
    unlock = hpn.decide(with_key)
    assert isinstance(unlock, Execute) and unlock.operator.name == "Unlock"
    hpn.executed(unlock.operator)  # it ran, but the key is lost meanwhile
    broken = hpn.decide(without_key)
    assert isinstance(broken, Execute) and broken.operator.name == "Break"
    assert hpn.stats.replans == {1: 1} and hpn.stats.restarts == 0
    again = hpn.decide(with_key)  # nothing ran since level 1 planned this subgoal
    assert hpn.stats.restarts == 1
    assert isinstance(again, Execute) and again.operator.name == "Unlock"
    stuck = hpn.decide(without_key)  # the loop again, with no action since the restart
    assert isinstance(stuck, Stuck) and "top goal twice" in stuck.reason
