"""Box operations against the same operations on expanded tuples."""

from itertools import product

from hypothesis import given, settings
from hypothesis import strategies as st

from services.pddl.boxes import Absent, Distinct, cut, join, match, place
from services.pddl.factorised import Factorised
from services.pddl.objectsets import from_ids, members

SETS = st.one_of(
    st.integers(0, 12).map(lambda i: frozenset({i})),  # single objects: the join's index
    st.frozensets(st.integers(0, 12), min_size=1, max_size=5),
)


def _boxes(arity: int, size: int, least: int = 0):
    return st.lists(st.tuples(*[SETS] * arity), min_size=least, max_size=size).map(
        lambda boxes: [tuple(from_ids(s) for s in box) for box in boxes]
    )


def _tuples(boxes) -> set[tuple[int, ...]]:
    return {t for box in boxes for t in product(*(list(members(s)) for s in box))}


@settings(max_examples=40)
@given(_boxes(2, 60, least=33), _boxes(2, 60, least=33))
def test_join_of_many_boxes(left, right):
    """``r(x, z) :- a(x, y), b(y, z)``; over 1,024 pairs, so they pair through the index."""
    joined = join(left, ("x", "y"), right, ("y", "z"), ("x", "z"))
    expected = {(x, z) for x, y in _tuples(left) for y2, z in _tuples(right) if y == y2}
    assert _tuples(joined) == expected


@given(_boxes(3, 6))
def test_match_constants_and_repeats(boxes):
    """The pattern ``(p ?x 3 ?x)``."""
    expected = {(x,) for x, c, x2 in _tuples(boxes) if c == 3 and x == x2}
    assert _tuples(match(boxes, ("?x", 3, "?x"), {})) == expected


@given(_boxes(1, 6))
def test_place_a_repeated_variable_on_the_diagonal(boxes):
    assert _tuples(place(boxes, ["?x"], ("?x", 5, "?x"))) == {(x, 5, x) for (x,) in _tuples(boxes)}


@given(_boxes(2, 6), _boxes(2, 4))
def test_static_tests(boxes, forbidden):
    names = ["?x", "?y"]
    tuples = _tuples(boxes)
    assert _tuples(cut(boxes, names, [Distinct("?x", "?y")])) == {
        (x, y) for x, y in tuples if x != y
    }
    assert _tuples(cut(boxes, names, [Distinct("?y", 4)])) == {(x, y) for x, y in tuples if y != 4}
    absent = Absent(("?y", "?x"), Factorised.from_boxes(2, forbidden))
    banned = _tuples(forbidden)
    assert _tuples(cut(boxes, names, [absent])) == {
        (x, y) for x, y in tuples if (y, x) not in banned
    }
