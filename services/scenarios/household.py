"""The household of the paper: its fixed context and the random world generator.

Fixed context (every household world has it, in this order)
    rooms kitchen, pantry, living-room, bathroom, garden, connected both ways
    kitchen and pantry, kitchen and living-room, living-room and garden,
    living-room and bathroom;
    furniture: two pantry shelves aligned left and right, a bathroom shelf, a dining table
    (kitchen), a couch table (living room), a flower bed (garden); the robot ``omnirob``
    with an empty arm; humans ``me`` (living room) and ``friend`` (garden); 7 drinks,
    4 glass shapes, 5 colours (cups and vases) of which 3 are also flower colours.

Generated objects (:func:`generate`)
    ``n`` world objects split 15 % cups, 30 % glasses, 20 % bottles, 15 % vases and 20 %
    flowers, rounded by largest remainder (ties go to the kind listed first) so the counts
    always sum to ``n``. Each vessel is empty with probability 0.3, else holds a uniformly
    drawn drink. Cups and vases get one of the 5 colours, flowers one of the 3 flower
    colours and a uniformly drawn kind (tulip, sunflower, rose), glasses one of the 4
    shapes. Vessels and vases stand on a uniformly drawn furniture; a flower stands in a
    uniformly drawn vase with probability 0.5 (if there is a vase), else on a furniture.
    The robot starts in a uniformly drawn room at no base (``nowhere``).

Determinism: all draws come from one ``random.Random(seed)`` in a fixed order, so a
``(n, seed)`` pair always yields the same problem text.
"""

from __future__ import annotations

import random

from services.scenarios.errors import GeneratorError
from services.scenarios.world import World

DOMAIN_NAME = "household"
ROBOT = "omnirob"
NOWHERE = "nowhere"
EMPTY = "empty"

ROOMS = ("kitchen", "pantry", "living-room", "bathroom", "garden")
DOORS = (
    ("kitchen", "pantry"),
    ("kitchen", "living-room"),
    ("living-room", "garden"),
    ("living-room", "bathroom"),
)
SIDES = ("left", "right")
# name -> (type, room, side or None)
FURNITURE = {
    "shelf-left": ("shelf", "pantry", "left"),
    "shelf-right": ("shelf", "pantry", "right"),
    "bathroom-shelf": ("shelf", "bathroom", None),
    "dining-table": ("table", "kitchen", None),
    "couch-table": ("table", "living-room", None),
    "flowerbed": ("flowerbed", "garden", None),
}
HUMANS = {"me": "living-room", "friend": "garden"}
DRINKS = ("water", "beer", "red-wine", "white-wine", "apple-juice", "orange-juice", "milk")
SHAPES = ("balloon", "flute", "tumbler", "beer-mug")
COLORS = ("red", "green", "blue", "yellow", "white")
FLOWER_COLORS = ("red", "yellow", "white")
FLOWER_KINDS = ("tulip", "sunflower", "rose")

# The original generator's object mix, in the order largest-remainder ties are broken.
OBJECT_MIX = (("cup", 15), ("glass", 30), ("bottle", 20), ("vase", 15), ("flower", 20))
EMPTY_VESSEL_PROBABILITY = 0.3
FLOWER_IN_VASE_PROBABILITY = 0.5


def object_counts(n: int) -> dict[str, int]:
    """How many objects of each kind a world of ``n`` objects has (sums to ``n``)."""
    if n < 0:
        raise GeneratorError(f"number of objects must be >= 0, got {n}")
    total = sum(percent for _, percent in OBJECT_MIX)
    counts = {kind: n * percent // total for kind, percent in OBJECT_MIX}
    remainders = sorted(
        range(len(OBJECT_MIX)),
        key=lambda i: (-(n * OBJECT_MIX[i][1] % total), i),
    )
    for i in remainders[: n - sum(counts.values())]:
        counts[OBJECT_MIX[i][0]] += 1
    return counts


def context(name: str, robot_room: str = "kitchen") -> World:
    """A household world holding only the fixed context, the robot in ``robot_room``."""
    if robot_room not in ROOMS:
        raise GeneratorError(f"unknown room {robot_room!r}; rooms are {', '.join(ROOMS)}")
    world = World(name, DOMAIN_NAME)
    for room in ROOMS:
        world.declare(room, "room")
    for side in SIDES:
        world.declare(side, "side")
    for furniture, (type_name, _, _) in FURNITURE.items():
        world.declare(furniture, type_name)
    world.declare(ROBOT, "robot")
    for human in HUMANS:
        world.declare(human, "human")
    for drink in DRINKS:
        world.declare(drink, "drink")
    for shape in SHAPES:
        world.declare(shape, "shape")
    for color in COLORS:
        world.declare(color, "color")

    for a, b in DOORS:
        world.add("connected", a, b)
        world.add("connected", b, a)
    world.add("arm-empty", ROBOT)
    for furniture, (_, room, aligned_side) in FURNITURE.items():
        world.assign("in", furniture, room)
        if aligned_side is not None:
            world.assign("aligned", furniture, aligned_side)
    for human, room in HUMANS.items():
        world.assign("in", human, room)
    world.assign("in", ROBOT, robot_room)
    world.assign("at", ROBOT, NOWHERE)
    return world


def generate(n: int, seed: int) -> World:
    """A random household world with ``n`` world objects (see the module docstring)."""
    counts = object_counts(n)
    rng = random.Random(seed)
    world = context(f"household-n{n}-s{seed}", robot_room=rng.choice(ROOMS))
    furniture = list(FURNITURE)

    def content() -> str:
        return EMPTY if rng.random() < EMPTY_VESSEL_PROBABILITY else rng.choice(DRINKS)

    for kind in ("cup", "glass", "bottle", "vase"):
        for i in range(1, counts[kind] + 1):
            obj = world.declare(f"{kind}{i}", kind)
            world.assign("position", obj, rng.choice(furniture))
            if kind in ("cup", "vase"):
                world.assign("colored", obj, rng.choice(COLORS))
            if kind == "glass":
                world.assign("shaped", obj, rng.choice(SHAPES))
            if kind != "vase":
                world.assign("contains", obj, content())

    vases = world.objects_of("vase")
    numbers = dict.fromkeys(FLOWER_KINDS, 0)
    for _ in range(counts["flower"]):
        kind = rng.choice(FLOWER_KINDS)
        numbers[kind] += 1
        flower = world.declare(f"{kind}{numbers[kind]}", kind)
        if vases and rng.random() < FLOWER_IN_VASE_PROBABILITY:
            world.assign("position", flower, rng.choice(vases))
        else:
            world.assign("position", flower, rng.choice(furniture))
        world.assign("colored", flower, rng.choice(FLOWER_COLORS))
    return world
