"""Partitions and the entropy score, on cases small enough to compute by hand.

The mini household's five transportables:

    object   position  contains  colored  type
    bottle1  shelf     juice     -        bottle
    cup1     table     water     red      cup
    cup2     table     juice     blue     cup
    cup3     shelf     water     red      cup
    rose     table     -         red      flower
"""

from __future__ import annotations

import math

import pytest

from services.goals.partitions import Kind, Partitioner, entropy
from services.goals.references import AbsentAtom, ObjectTerm, RelationAtom, format_atom
from services.goals.vocabulary import Vocabulary, Weights
from services.goals.world import World, world_for
from services.pddl import Domain, parse_problem

PLAIN = Vocabulary(named_by_default=False)


def test_entropy_by_hand() -> None:
    assert entropy([1, 1]) == pytest.approx(1.0)
    assert entropy([2, 2, 1]) == pytest.approx(-(2 * 0.4 * math.log2(0.4) + 0.2 * math.log2(0.2)))
    assert entropy([4]) == 0.0
    assert entropy([]) == 0.0
    assert entropy([1, 1, 1, 1]) == pytest.approx(2.0)


def test_scores_of_every_partition(world: World) -> None:
    options = Partitioner(world, PLAIN).options(world.of_type("transportable").mask)
    scores = {o.key: round(o.score, 4) for o in options}
    assert scores == {
        "contains@0": round(entropy([2, 2, 1]), 4),  # water 2, juice 2, other 1
        "colored@0": round(entropy([3, 1, 1]), 4),  # red 3, blue 1, other 1
        "type:transportable": round(entropy([3, 1, 1]), 4),  # cup 3, bottle 1, flower 1
        "position@0": round(entropy([3, 2]), 4),  # table 3, shelf 2
    }
    # The highest entropy wins; colour and type tie and the tie goes to the type
    # (same number of entries; kind order puts types before relations).
    assert [o.key for o in options] == [
        "contains@0",
        "type:transportable",
        "colored@0",
        "position@0",
    ]


def test_materialized_entries_and_other(world: World) -> None:
    partitioner = Partitioner(world, PLAIN)
    candidates = world.of_type("transportable").mask
    partition = partitioner.materialize(partitioner.best(candidates), candidates)
    entries = {part.atom: world.wrap(part.mask).names() for part in partition.parts}
    assert entries == {
        RelationAtom("contains", 0, (ObjectTerm("juice"),)): ("bottle1", "cup2"),
        RelationAtom("contains", 0, (ObjectTerm("water"),)): ("cup1", "cup3"),
    }
    assert world.wrap(partition.other).names() == ("rose",)
    assert partition.other_atoms == (AbsentAtom("contains", 0),)


def test_weights_change_the_choice(world: World) -> None:
    heavy = Vocabulary(named_by_default=False, weights=Weights(symbols={"position": 2.0}))
    best = Partitioner(world, heavy).best(world.of_type("transportable").mask)
    assert best is not None and best.key == "position@0"  # 2 x 0.971 > 1.522


def test_identity_partition_lists_named_candidates(world: World) -> None:
    named = Vocabulary(weights=Weights(identity=10.0))  # every object is named
    best = Partitioner(world, named).best(world.of_type("transportable").mask)
    assert best is not None and best.kind is Kind.IDENTITY and best.sizes == (1, 1, 1, 1, 1)


def test_a_partition_must_split(world: World) -> None:
    partitioner = Partitioner(world, PLAIN)
    # cup1 and cup3 share colour and content; only the position splits them.
    options = partitioner.options(world.objects(["cup1", "cup3"]).mask)
    assert [o.key for o in options] == ["position@0"]
    assert partitioner.options(world.objects(["cup1"]).mask) == []


def test_max_entries_drops_wide_partitions(world: World) -> None:
    narrow = Vocabulary(named_by_default=False, max_entries=2)
    options = Partitioner(world, narrow).options(world.of_type("transportable").mask)
    assert [o.key for o in options] == ["position@0"]


def test_when_nothing_fits_the_narrowest_is_offered(world: World) -> None:
    tiny = Vocabulary(named_by_default=False, max_entries=1)
    options = Partitioner(world, tiny).options(world.of_type("transportable").mask)
    assert [o.key for o in options] == ["position@0"]


SHELVES = """
(define (problem shelves) (:domain mini-household)
  (:objects kitchen pantry - room  s1 s2 s3 - furniture  robby - robot
            c1 c2 c3 c4 - cup)
  (:init (= (in s1) kitchen) (= (in s2) pantry) (= (in s3) pantry) (= (in robby) kitchen)
         (= (position c1) s1) (= (position c2) s2) (= (position c3) s3)
         (= (position c4) s3)))
"""


def test_nested_partition_groups_too_many_values(domain: Domain) -> None:
    world = world_for(parse_problem(SHELVES, domain))
    vocabulary = Vocabulary(named_by_default=False, max_entries=2)
    partitioner = Partitioner(world, vocabulary)
    cups = world.of_type("cup").mask
    best = partitioner.best(cups)
    assert best is not None and best.kind is Kind.NESTED and best.key == "position@0/in@0"
    partition = partitioner.materialize(best, cups)
    formulas = {
        format_atom(part.atom, 0): world.wrap(part.mask).names() for part in partition.parts
    }
    assert formulas == {
        "position(x, y) ∧ furniture(y) ∧ in(y, kitchen)": ("c1",),
        "position(x, y) ∧ furniture(y) ∧ in(y, pantry)": ("c2", "c3", "c4"),
    }


def test_non_functional_features_score_what_they_tell_apart(world: World) -> None:
    # The table holds cup1, cup2 and the rose; the shelf holds cup3 and bottle1. Read from
    # the base's side, position lists five values but tells apart only two sets: one bit,
    # like the room and the robot's place (at the table), which win the tie with fewer
    # entries (then by name).
    partitioner = Partitioner(world, PLAIN)
    furniture = world.of_type("furniture").mask
    scores = {o.key: round(o.score, 4) for o in partitioner.options(furniture)}
    assert scores == {"at@1": 1.0, "in@0": 1.0, "position@1": 1.0}
    assert [o.key for o in partitioner.options(furniture)] == ["at@1", "in@0", "position@1"]
    holding = next(o for o in partitioner.options(furniture) if o.key == "position@1")
    partition = partitioner.materialize(holding, furniture)
    # One entry per distinct set of objects: cup2 and the rose add nothing to cup1.
    assert [(format_atom(p.atom, 0), world.wrap(p.mask).names()) for p in partition.parts] == [
        ("position(bottle1, x)", ("shelf",)),
        ("position(cup1, x)", ("table",)),
    ]
