"""Generated household problems for scaling tests, after the paper's scenario generator.

N world objects are split 15% cups, 30% glasses, 20% bottles, 15% vases and 20% flowers
over a fixed context: five rooms, one robot, two humans, three shelves, a dining table, a
couch table and a flower bed. The seed is an argument, so every world is reproducible.
"""

from __future__ import annotations

import random

ROOMS = ("kitchen", "pantry", "living-room", "garden", "bathroom")
DOORS = (
    ("kitchen", "pantry"),
    ("kitchen", "living-room"),
    ("living-room", "garden"),
    ("living-room", "bathroom"),
)
FURNITURE = {
    "shelf-left": ("shelf", "pantry"),
    "shelf-right": ("shelf", "pantry"),
    "shelf-bath": ("shelf", "bathroom"),
    "dining-table": ("table", "kitchen"),
    "couch-table": ("table", "living-room"),
    "flower-bed": ("flowerbed", "garden"),
}
HUMANS = {"me": "living-room", "friend": "garden"}
DRINKS = ("water", "beer", "red-wine", "white-wine", "apple-juice", "milk", "tea")
COLORS = ("red", "green", "blue", "yellow", "white")
SHAPES = ("balloon", "flute", "tumbler", "mug")
SHARES = (("cup", 0.15), ("glass", 0.30), ("bottle", 0.20), ("vase", 0.15))
FLOWERS = ("tulip", "sunflower", "rose")


def household_problem(objects: int, seed: int) -> str:
    """The text of a household problem with ``objects`` world objects."""
    rng = random.Random(seed)
    kinds: list[str] = []
    for kind, share in SHARES:
        kinds += [kind] * round(objects * share)
    kinds += [rng.choice(FLOWERS) for _ in range(objects - len(kinds))]
    names = [f"{kind}{i}" for i, kind in enumerate(kinds)]
    declarations = [f"{n} - {k}" for n, k in zip(names, kinds, strict=True)]
    declarations += [f"{r} - room" for r in ROOMS]
    declarations += [f"{f} - {t}" for f, (t, _) in FURNITURE.items()]
    declarations += [f"{h} - human" for h in HUMANS]
    declarations += ["omnirob - robot"]
    declarations += [f"{d} - drink" for d in DRINKS]
    declarations += [f"{c} - color" for c in COLORS]
    declarations += [f"{s} - shape" for s in SHAPES]
    init = ["(arm-empty omnirob)", "(= (in omnirob) kitchen)", "(= (at omnirob) nowhere)"]
    init += [f"(connected {a} {b})" for a, b in DOORS] + [f"(connected {b} {a})" for a, b in DOORS]
    init += [f"(= (in {f}) {room})" for f, (_, room) in FURNITURE.items()]
    init += [f"(= (in {h}) {room})" for h, room in HUMANS.items()]
    vases = [n for n, k in zip(names, kinds, strict=True) if k == "vase"]
    for name, kind in zip(names, kinds, strict=True):
        if kind in FLOWERS and vases and rng.random() < 0.5:
            init.append(f"(= (position {name}) {rng.choice(vases)})")
        else:
            init.append(f"(= (position {name}) {rng.choice(list(FURNITURE))})")
        if kind in ("cup", "glass", "bottle"):
            content = rng.choice(("empty", *DRINKS))
            init.append(f"(= (contains {name}) {content})")
        if kind in ("cup", "vase") or kind in FLOWERS:
            init.append(f"(= (colored {name}) {rng.choice(COLORS)})")
        if kind == "glass":
            init.append(f"(= (shaped {name}) {rng.choice(SHAPES)})")
    lines = "\n    ".join
    return (
        f"(define (problem household-{objects}-{seed})\n  (:domain household)\n"
        f"  (:objects\n    {lines(declarations)})\n  (:init\n    {lines(init)}))\n"
    )
