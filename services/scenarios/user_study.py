"""The paper's user-study worlds S1-S5, built by hand on the household's fixed context.

All five share one furnished household (below) and differ in the room the robot starts
in, as the study's scenarios were "generated beforehand to get comparable results". The
objects are chosen so that every task has distractors that a careless reference would
also match:

S1  move the robot (starting in the kitchen) to the garden: two rooms away.
S2  drink beer using a beer mug: two beer mugs, one with beer, one empty (a beer bottle
    stands by), and beer in a bottle and a cup as well.
S3  arrange a red flower in a red vase: red roses and a red tulip; red and green vases,
    one red vase already holding a yellow tulip.
S4  place a red rose on the couch table: one red rose in a green vase, one on the dining
    table, plus a red tulip and a yellow rose.
S5  give a red wine glass with red wine to the friend: the only balloon glass is empty
    and red wine is in a bottle and in a tumbler, so the task takes two goals, pour then
    give (the paper's observation).

``domains/household/scenarios/<name>.pddl`` are the texts written by
:func:`write_problems`; a test keeps them equal to what this module builds.
"""

from __future__ import annotations

from pathlib import Path

from services.scenarios.household import context
from services.scenarios.world import World

ROBOT_ROOMS = {
    "s1-move-to-garden": "kitchen",
    "s2-drink-beer": "pantry",
    "s3-arrange-red-flower": "bathroom",
    "s4-red-rose-on-couch-table": "garden",
    "s5-red-wine-for-friend": "kitchen",
}

# name -> (type, position, colour or shape, content); colour for cups, vases and flowers,
# shape for glasses; None where the attribute does not apply.
_OBJECTS: tuple[tuple[str, str, str, str | None, str | None], ...] = (
    ("cup1", "cup", "dining-table", "red", "water"),
    ("cup2", "cup", "shelf-left", "blue", "empty"),
    ("cup3", "cup", "couch-table", "green", "beer"),
    ("glass1", "glass", "dining-table", "balloon", "empty"),
    ("glass2", "glass", "couch-table", "tumbler", "red-wine"),
    ("glass3", "glass", "shelf-right", "beer-mug", "beer"),
    ("glass4", "glass", "dining-table", "beer-mug", "empty"),
    ("glass5", "glass", "bathroom-shelf", "flute", "white-wine"),
    ("glass6", "glass", "couch-table", "tumbler", "water"),
    ("bottle1", "bottle", "dining-table", None, "beer"),
    ("bottle2", "bottle", "shelf-left", None, "red-wine"),
    ("bottle3", "bottle", "shelf-right", None, "orange-juice"),
    ("vase1", "vase", "shelf-right", "green", None),
    ("vase2", "vase", "couch-table", "red", None),
    ("vase3", "vase", "bathroom-shelf", "red", None),
    ("rose1", "rose", "vase1", "red", None),
    ("rose2", "rose", "dining-table", "red", None),
    ("rose3", "rose", "flowerbed", "yellow", None),
    ("tulip1", "tulip", "vase3", "yellow", None),
    ("tulip2", "tulip", "flowerbed", "red", None),
    ("sunflower1", "sunflower", "flowerbed", "yellow", None),
)


def build(name: str) -> World:
    """The world of scenario ``name`` (a key of :data:`ROBOT_ROOMS`)."""
    world = context(name, robot_room=ROBOT_ROOMS[name])
    for obj, type_name, position, look, content in _OBJECTS:
        world.declare(obj, type_name)
        world.assign("position", obj, position)
        if look is not None:
            world.assign("shaped" if type_name == "glass" else "colored", obj, look)
        if content is not None:
            world.assign("contains", obj, content)
    return world


def write_problems(folder: Path) -> list[Path]:
    """Write every scenario's problem to ``folder/<name>.pddl``; returns the paths."""
    paths = []
    for name in ROBOT_ROOMS:
        path = folder / f"{name}.pddl"
        path.write_text(build(name).to_pddl(), encoding="utf-8")
        paths.append(path)
    return paths
