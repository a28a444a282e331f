"""The state index: features, functional flags, types with several parents."""

from __future__ import annotations

from services.goals.world import Feature, World


def test_objects_are_numbered_in_sorted_name_order(world: World) -> None:
    assert list(world.names) == sorted(world.names)
    assert "empty" in world.names  # domain constants are objects too


def test_fluent_subject_position_is_functional_and_value_position_is_not(world: World) -> None:
    subject = world.features[Feature("position", 0)]
    value = world.features[Feature("position", 1)]
    assert subject.functional
    assert not value.functional  # the table holds cup1, cup2 and the rose
    table = value.value_code(("cup1",))
    assert table is not None
    assert world.wrap(subject.having(subject.value_code(("table",)))).names() == (
        "cup1",
        "cup2",
        "rose",
    )


def test_counts_are_per_value_over_the_candidates(world: World) -> None:
    index = world.features[Feature("contains", 0)]
    counts = index.counts(world.of_type("cup").mask)
    assert dict(zip(index.values, counts.tolist(), strict=True)) == {("juice",): 1, ("water",): 2}


def test_most_specific_type_with_two_parents_prefers_the_smaller_type(world: World) -> None:
    # cup and bottle are vessels and transportables; vessel has 4 objects, transportable 5.
    assert world.most_specific_type(world.objects(["cup1", "bottle1"]).mask) == "vessel"
    assert world.most_specific_type(world.objects(["cup1", "rose"]).mask) == "transportable"
    assert world.most_specific_type(world.objects(["cup1", "cup2"]).mask) == "cup"
    assert world.most_specific_type(world.objects(["cup1", "table"]).mask) == "object"


def test_type_counts_include_ancestors(world: World) -> None:
    counts = world.type_counts(world.objects(["cup1", "bottle1", "rose"]).mask)
    assert counts["transportable"] == 3
    assert counts["vessel"] == 2
    assert counts["flower"] == 1
    assert counts["object"] == 3


def test_object_sets_compare_by_membership(world: World) -> None:
    a = world.objects(["cup1", "cup2"])
    b = world.objects(["cup2", "cup1", "not-an-object"])
    assert a == b and hash(a) == hash(b)
    assert (a & world.objects(["cup2"])).names() == ("cup2",)
    assert world.objects(["cup2"]) <= a
    assert "cup1" in a and "cup3" not in a
