"""`refplan watch --tree`: HPN's plan tree, as published on planner/tree, as an outline."""

from __future__ import annotations

import argparse
import queue
from typing import Any

import msgspec

from schemas.base import Topic
from schemas.plantree import PLANNER_TREE, PlanTree
from services.cli import watch
from services.cli.render import tree_text
from services.hpn.agent import Execute, Hpn
from services.tableclear.order import PickOrder
from services.tableclear.scene import seed_scene
from services.tableclear.theory import FINEST_LEVEL, TableTheory, clearing_goal
from services.tableclear.world import TableWorld


def _seed_tree() -> PlanTree:
    world = TableWorld.initial(seed_scene())
    hpn = Hpn(TableTheory(PickOrder.MIN_EE_DISTANCE), clearing_goal(world), FINEST_LEVEL)
    assert isinstance(hpn.decide(world), Execute)
    return hpn.tree()


def test_the_tree_prints_one_level_deeper_per_layer_with_its_current_steps():
    lines = tree_text(_seed_tree()).splitlines()
    heads = [line for line in lines if "level " in line]
    assert [line.split(":")[0] for line in heads] == ["level 0", "  level 1", "    level 2"]
    assert lines[1].startswith(" > Place(") and lines[1].endswith("(abstract)")
    assert lines[2].startswith("   Later(") and lines[2].endswith("(deferred)")
    current = [line.strip() for line in lines if line.strip().startswith(">")]
    assert len(current) == 3 and current[-1].startswith("> Pick(")  # the primitive run now
    assert tree_text(PlanTree(layers=())) == "(empty plan tree)"


class _Bus:
    def __init__(self) -> None:
        self.callbacks: dict[str, Any] = {}

    def subscribe(self, topic: Topic[Any, Any], callback: Any) -> None:
        self.callbacks[topic.path] = callback


def _subscribed(*flags: str) -> tuple[_Bus, queue.Queue[str]]:
    parser = argparse.ArgumentParser()
    watch.add_arguments(parser)
    bus, lines = _Bus(), queue.Queue[str]()
    watch.subscribe(bus, parser.parse_args(list(flags)), set(), lines)  # type: ignore[arg-type]
    return bus, lines


def test_watch_subscribes_to_trees_only_with_the_flag_and_prints_each_published():
    bus, _ = _subscribed()
    assert PLANNER_TREE.path not in bus.callbacks
    bus, lines = _subscribed("--tree", "--goal", "g1")
    tree = msgspec.structs.replace(_seed_tree(), goal_id="g1")
    bus.callbacks[PLANNER_TREE.path](msgspec.structs.replace(tree, goal_id="g2"), "key")
    bus.callbacks[PLANNER_TREE.path](tree, "key")
    assert lines.get_nowait() == tree_text(tree)
    assert lines.empty()  # the other goal's tree was not printed
    bus, lines = _subscribed("--tree", "--json")
    bus.callbacks[PLANNER_TREE.path](tree, "key")
    assert msgspec.json.decode(lines.get_nowait(), type=PlanTree) == tree
