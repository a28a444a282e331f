"""Descriptions: as specific as needed to tell an object apart, and no more."""

from __future__ import annotations

from services.goals.partitions import Partitioner
from services.goals.references import ObjectTerm, Reference, RelationAtom, TypeAtom
from services.goals.vocabulary import Vocabulary
from services.goals.words import Describer
from services.goals.world import World


def describer(world: World, vocabulary: Vocabulary) -> Describer:
    return Describer(world, vocabulary, Partitioner(world, vocabulary).named)


def test_named_objects_read_as_their_words(world: World, vocabulary: Vocabulary) -> None:
    words = describer(world, vocabulary)
    assert words.describe("table") == "the table"
    assert words.describe("water") == "water"
    assert words.describe("robby") == "the robot"


def test_a_type_alone_is_enough_for_the_only_bottle(world: World, vocabulary: Vocabulary) -> None:
    assert describer(world, vocabulary).describe("bottle1") == "the bottle"


def test_descriptions_drop_attributes_the_others_make_unnecessary(
    world: World, vocabulary: Vocabulary
) -> None:
    words = describer(world, vocabulary)
    # cup3 is the only cup on the shelf: its colour (preferred, tried first) does not
    # single it out and the position alone does, so the colour is dropped.
    assert words.describe("cup3") == "the cup on the shelf"
    assert words.describe("cup2") == "the blue cup"
    # cup1: red rules out cup2, the table rules out cup3; neither suffices alone.
    assert words.describe("cup1") == "the red cup on the table"


def test_object_reference_is_the_description_as_a_formula(
    world: World, vocabulary: Vocabulary
) -> None:
    words = describer(world, vocabulary)
    reference = words.object_reference(world.index["cup1"])
    assert reference.formula() == "cup(x) ∧ colored(x, red) ∧ position(x, table)"
    assert reference.denote(world).names() == ("cup1",)


def test_presentable_nests_a_reference_for_unnamed_values(
    world: World, vocabulary: Vocabulary
) -> None:
    words = describer(world, vocabulary)
    atom = RelationAtom("position", 1, (ObjectTerm("cup3"),))  # the base holding cup3
    nested = words.presentable(atom)
    assert Reference((nested,)).formula() == "position(y, x) ∧ cup(y) ∧ position(y, shelf)"
    assert words.label(nested) == "holding the cup on the shelf"


def test_reference_words_use_adjectives_and_articles(world: World, vocabulary: Vocabulary) -> None:
    words = describer(world, vocabulary)
    red_cups = Reference((TypeAtom("cup"), RelationAtom("colored", 0, (ObjectTerm("red"),))))
    assert words.reference(red_cups, 2) == "a red cup"
    assert words.reference(red_cups, 1) == "the red cup"


def test_default_words_without_a_vocabulary(world: World) -> None:
    words = describer(world, Vocabulary.default())
    assert words.describe("cup1") == "cup1"  # every object is named by default
    unnamed = describer(world, Vocabulary(named_by_default=False))
    assert unnamed.describe("cup2") == "the cup with colored blue"  # blue: no attributes
