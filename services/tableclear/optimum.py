"""The exact optimum of a table's execution cost: dynamic programming over subsets.

The model is the one every strategy is charged in: cups go to the tray one at a time,
the k-th into the k-th slot of the filling order; before each grasp and each place the
base may move to any station that reaches the target (base cost: its travel), and the
hand travels straight from its last target (arm cost, with the lifts). A cup may be
grasped once the cups blocking it are on the tray. The state after placing is (the set
placed, the station): the hand is then at the last slot filled. Time and memory grow as
2^N * N * stations^3, so `DEFAULT_MAX_CUPS` bounds where it is computed.
"""

from __future__ import annotations

import math

from services.tableclear.world import TableWorld, arm_cost, base_cost

DEFAULT_MAX_CUPS = 12


def optimal_cost(world: TableWorld, max_cups: int = DEFAULT_MAX_CUPS) -> float | None:
    """The cheapest cost of clearing ``world`` (hand empty, nothing on the tray yet
    expected), or None when it has more than ``max_cups`` cups or cannot be cleared."""
    cups = sorted(world.cups)
    if len(cups) > max_cups or world.held is not None:
        return None
    scene = world.scene
    index = {cup: i for i, cup in enumerate(cups)}
    blockers = [sum(1 << index[b] for b in world.grasp_blockers(cup)) for cup in cups]
    slots = world.slots()
    if len(slots) < len(cups):
        return None
    poses = [world.cups[cup] for cup in cups]
    pick_stations = [world.stations_reaching(pose) for pose in poses]
    slot_stations = [world.stations_reaching(slot) for slot in slots]
    best: dict[tuple[int, int], float] = {(0, world.station): 0.0}
    for count in range(len(cups)):
        layer = {key: cost for key, cost in best.items() if key[0].bit_count() == count}
        hand = world.ee if count == 0 else slots[count - 1]
        slot = slots[count]
        for (mask, station), cost in layer.items():
            for cup in range(len(cups)):
                if mask >> cup & 1 or blockers[cup] & ~mask:
                    continue
                reach = cost + arm_cost(scene, hand, poses[cup]) + arm_cost(scene, poses[cup], slot)
                for grasp_at in pick_stations[cup]:
                    to_grasp = reach + base_cost(scene, station, grasp_at)
                    for place_at in slot_stations[count]:
                        total = to_grasp + base_cost(scene, grasp_at, place_at)
                        key = (mask | 1 << cup, place_at)
                        if total < best.get(key, math.inf):
                            best[key] = total
    full = (1 << len(cups)) - 1
    finals = [cost for (mask, _), cost in best.items() if mask == full]
    return min(finals) if finals else None
