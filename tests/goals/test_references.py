"""Referring expressions: denotation and formula text on the mini household."""

from __future__ import annotations

from services.goals.references import (
    ANY,
    AbsentAtom,
    ActionAtom,
    IdentityAtom,
    NestedTerm,
    NotAtom,
    ObjectTerm,
    Reference,
    RelationAtom,
    TypeAtom,
)
from services.goals.world import World


def names(reference: Reference, world: World) -> tuple[str, ...]:
    return reference.denote(world).names()


def test_type_and_attribute_conjunction(world: World) -> None:
    reference = Reference((TypeAtom("cup"), RelationAtom("contains", 0, (ObjectTerm("water"),))))
    assert names(reference, world) == ("cup1", "cup3")
    assert reference.formula() == "cup(x) ∧ contains(x, water)"


def test_type_reference_includes_subtypes(world: World) -> None:
    assert names(Reference((TypeAtom("vessel"),)), world) == ("bottle1", "cup1", "cup2", "cup3")


def test_individual_reference_reads_as_the_name(world: World) -> None:
    reference = Reference((IdentityAtom("water"),))
    assert names(reference, world) == ("water",)
    assert reference.formula() == "water"


def test_object_in_the_value_position(world: World) -> None:
    # "the base cup3 stands on"
    reference = Reference((RelationAtom("position", 1, (ObjectTerm("cup3"),)),))
    assert names(reference, world) == ("shelf",)
    assert reference.formula() == "position(cup3, x)"


def test_nested_reference_is_existential(world: World) -> None:
    in_pantry = Reference((RelationAtom("in", 0, (ObjectTerm("pantry"),)),))
    reference = Reference((RelationAtom("position", 0, (NestedTerm(in_pantry),)),))
    assert names(reference, world) == ("bottle1", "cup3")
    assert reference.formula() == "position(x, y) ∧ in(y, pantry)"


def test_any_term_matches_every_value(world: World) -> None:
    reference = Reference((RelationAtom("colored", 0, (ANY,)),))
    assert names(reference, world) == ("cup1", "cup2", "cup3", "rose")


def test_absent_and_negated_atoms(world: World) -> None:
    uncoloured = Reference((TypeAtom("transportable"), AbsentAtom("colored", 0)))
    assert names(uncoloured, world) == ("bottle1",)
    assert uncoloured.formula() == "transportable(x) ∧ ¬∃y colored(x, y)"
    not_water = Reference((TypeAtom("content"), NotAtom(IdentityAtom("water"))))
    assert names(not_water, world) == ("empty", "juice")
    assert not_water.formula() == "content(x) ∧ x ≠ water"


def test_action_reference_is_the_macro_of_its_effects(world: World) -> None:
    # drop(robby, x, table): its effect (position x) = table, true now of three objects.
    reference = Reference((ActionAtom("drop", 1, (ObjectTerm("robby"), ObjectTerm("table"))),))
    assert names(reference, world) == ("cup1", "cup2", "rose")
    assert reference.formula() == "drop(robby, x, table)"


def test_unknown_symbols_and_types_denote_nothing(world: World) -> None:
    assert names(Reference((RelationAtom("smells", 0, (ObjectTerm("red"),)),)), world) == ()
    assert names(Reference((TypeAtom("teapot"),)), world) == ()


def test_empty_reference_is_true_of_everything(world: World) -> None:
    assert len(Reference().denote(world)) == world.size


def test_refining_the_type_replaces_it(world: World) -> None:
    reference = Reference(
        (TypeAtom("transportable"), RelationAtom("contains", 0, (ObjectTerm("water"),)))
    )
    assert reference.with_type("cup").formula() == "cup(x) ∧ contains(x, water)"


def test_uniqueness(world: World) -> None:
    assert Reference((TypeAtom("bottle"),)).is_unique(world)
    assert not Reference((TypeAtom("cup"),)).is_unique(world)
    assert not Reference((TypeAtom("teapot"),)).is_unique(world)
