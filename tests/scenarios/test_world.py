"""World: the generators' output and its PDDL text."""

from __future__ import annotations

import pytest

from services.scenarios.errors import WorldError
from services.scenarios.world import World


def test_text_lists_objects_by_type_then_atoms_then_values():
    world = World("tiny", "household")
    world.declare("cup1", "cup")
    world.declare("t", "table")
    world.declare("cup2", "cup")
    world.add("arm-empty", "r")
    world.assign("position", "cup1", "t")
    world.assign("position", "cup1", "nowhere")
    assert world.to_pddl() == (
        "(define (problem tiny)\n"
        "  (:domain household)\n"
        "  (:objects\n"
        "    cup1 cup2 - cup\n"
        "    t - table)\n"
        "  (:init\n"
        "    (arm-empty r)\n"
        "    (= (position cup1) nowhere)))\n"
    )


def test_goal_is_written_when_given():
    world = World("g", "d", goal="(arm-empty r)")
    assert world.to_pddl().endswith("  (:goal (arm-empty r)))\n")


def test_declaring_a_name_twice_names_it():
    world = World("w", "d")
    world.declare("cup1", "cup")
    with pytest.raises(WorldError, match=r"'cup1'.*'cup'.*'glass'"):
        world.declare("cup1", "glass")
