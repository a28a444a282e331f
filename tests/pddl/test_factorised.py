"""Factorised relations and object bitsets against plain Python sets of tuples."""

import random
from itertools import product

import pytest
from hypothesis import given
from hypothesis import strategies as st

from services.pddl.factorised import Factorised
from services.pddl.objectsets import ObjectIndex, from_ids, ids_array, members

# Ids up to 80 so that some sets are large enough for the numpy conversions.
IDS = st.integers(0, 80)


@st.composite
def relations(draw, arity=None):
    arity = draw(st.integers(0, 3)) if arity is None else arity
    tuples = draw(st.sets(st.tuples(*[IDS] * arity), max_size=50))
    return arity, tuples


@st.composite
def box_lists(draw):
    arity = draw(st.integers(1, 3))
    sets = st.frozensets(st.integers(0, 40), max_size=12)
    boxes = draw(st.lists(st.tuples(*[sets] * arity), max_size=8))
    return arity, boxes


def _tuples(boxes) -> set[tuple[int, ...]]:
    return {t for box in boxes for t in product(*(sorted(members(s)) for s in box))}


@given(st.sets(IDS))
def test_bitsets_round_trip(ids):
    bits = from_ids(ids)
    assert bits.bit_count() == len(ids)
    assert list(members(bits)) == sorted(ids) == ids_array(bits).tolist()


def test_object_index_puts_rare_types_first_and_drops_unknown_names():
    types = {"cup1": "cup", "cup2": "cup", "cup3": "cup", "kitchen": "room", "me": "human"}
    order = ObjectIndex.ordered(types)
    assert order == ["me", "kitchen", "cup1", "cup2", "cup3"]
    index = ObjectIndex(order)
    assert index.bits(["me", "cup2", "nobody"]) == 0b1001
    assert index.names(0b1001) == {"me", "cup2"}
    assert index.get("nobody") is None


@given(relations())
def test_tuples_count_and_membership(relation):
    arity, tuples = relation
    stored = Factorised.from_tuples(arity, tuples)
    assert set(stored.tuples()) == tuples
    assert stored.count() == len(tuples)
    assert bool(stored) == bool(tuples)
    assert all(stored.contains(t) for t in tuples)
    outside = product(range(81, 83), repeat=arity) if arity else ()
    assert not any(stored.contains(t) for t in outside)


@pytest.mark.parametrize("ids", [(), (1,), (1, 2, 3)])
def test_membership_of_a_tuple_of_another_length_is_an_error(ids):
    stored = Factorised.from_tuples(2, {(1, 2)})
    with pytest.raises(ValueError, match=rf"arity 2 holds no {len(ids)}-tuple"):
        stored.contains(ids)


@pytest.mark.parametrize("other", [Factorised.empty(1), Factorised.from_tuples(3, {(1, 2, 3)})])
def test_relations_of_different_arities_do_not_combine(other):
    pair = Factorised.from_tuples(2, {(1, 2)})
    for combine in (pair.union, pair.difference):
        with pytest.raises(ValueError, match=rf"arity 2 and {other.arity} do not combine"):
            combine(other)


@given(relations())
def test_boxes_are_disjoint_and_cover_the_relation(relation):
    arity, tuples = relation
    boxes = Factorised.from_tuples(arity, tuples).boxes()
    sizes = [len(_tuples([box])) for box in boxes]
    assert _tuples(boxes) == tuples
    assert sum(sizes) == len(tuples)


@given(box_lists())
def test_the_form_is_canonical(boxes):
    """The same tuples give the same trie, however they were put together."""
    arity, sets = boxes
    bitsets = [tuple(from_ids(s) for s in box) for box in sets]
    expected = _tuples(bitsets)
    built = Factorised.from_boxes(arity, bitsets)
    assert built == Factorised.from_tuples(arity, expected)
    assert hash(built) == hash(Factorised.from_tuples(arity, expected))
    assert built.count() == len(expected)


@given(st.integers(0, 3).flatmap(lambda k: st.tuples(relations(k), relations(k))))
def test_union_and_difference(pair):
    (arity, a), (_, b) = pair
    left, right = Factorised.from_tuples(arity, a), Factorised.from_tuples(arity, b)
    assert left.union(right) == Factorised.from_tuples(arity, a | b)
    assert left.difference(right) == Factorised.from_tuples(arity, a - b)


def test_a_product_is_one_box():
    flowers, vases = from_ids(range(0, 2000)), from_ids(range(2000, 3500))
    rows = [(from_ids([f]), vases) for f in range(0, 2000, 7)]
    stored = Factorised.from_boxes(2, [(flowers, vases), *rows])
    assert stored.boxes() == ((flowers, vases),)
    assert stored.count() == 2000 * 1500


@pytest.mark.parametrize("seed", range(5))
def test_many_overlapping_boxes(seed):
    """Past 16 overlapping sets, blocks are refined through labels of objects."""
    rng = random.Random(seed)
    boxes = [
        tuple(from_ids(rng.sample(range(60), rng.randint(1, 20))) for _ in range(3))
        for _ in range(40)
    ]
    built = Factorised.from_boxes(3, boxes)
    assert built == Factorised.from_tuples(3, _tuples(boxes))


def test_union_and_difference_of_many_groups():
    """Enough groups on both sides that overlapping groups are found by an id map."""
    rng = random.Random(0)
    a = {(x, rng.randrange(200)) for x in range(150) for _ in range(2)}
    b = {(x, rng.randrange(200)) for x in range(75, 225) for _ in range(2)}
    left, right = Factorised.from_tuples(2, a), Factorised.from_tuples(2, b)
    assert len(left.boxes()) * len(right.boxes()) > 4096
    assert left.union(right) == Factorised.from_tuples(2, a | b)
    assert left.difference(right) == Factorised.from_tuples(2, a - b)
