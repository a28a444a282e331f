"""Counting messages of single constraints against sums over their expanded tuples."""

from itertools import product

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from services.pddl.constraints import Constraint, Kind, message, revise
from services.pddl.factorised import Factorised
from services.pddl.objectsets import from_ids, members

SIZE = 8
OBJECTS = st.sets(st.integers(0, SIZE - 1), min_size=1)
WEIGHTS = st.lists(st.integers(0, 5), min_size=SIZE, max_size=SIZE)


def _constraint(kind, tuples):
    boxes = Factorised.from_tuples(2, tuples).boxes()
    return Constraint(kind, ("?x", "?y"), ("?x", "?y"), boxes)


@pytest.mark.parametrize("dtype", [np.int64, object])
@pytest.mark.parametrize("kind", [Kind.REACHED, Kind.ABSENT, Kind.DISTINCT])
@given(
    tuples=st.sets(st.tuples(st.integers(0, SIZE - 1), st.integers(0, SIZE - 1))),
    x=OBJECTS,
    y=OBJECTS,
    weights=WEIGHTS,
)
def test_message_sums_weights_of_allowed_tuples(kind, dtype, tuples, x, y, weights):
    constraint = _constraint(kind, tuples)
    domains = {"?x": from_ids(x), "?y": from_ids(y)}
    w = np.array(weights, dtype)
    got = message(constraint, "?x", {"?y": w}, domains, SIZE, dtype)

    def allowed(a, b):
        return {
            Kind.REACHED: (a, b) in tuples,
            Kind.ABSENT: (a, b) not in tuples,
            Kind.DISTINCT: a != b,
        }[kind]

    expected = [sum(weights[b] for b in y if allowed(a, b)) if a in x else 0 for a in range(SIZE)]
    assert [int(v) for v in got] == expected


@pytest.mark.parametrize("kind", [Kind.REACHED, Kind.ABSENT, Kind.DISTINCT])
@given(
    tuples=st.sets(st.tuples(st.integers(0, SIZE - 1), st.integers(0, SIZE - 1))),
    x=OBJECTS,
    y=OBJECTS,
)
def test_revise_keeps_exactly_the_supported_values(kind, tuples, x, y):
    constraint = _constraint(kind, tuples)
    domains = {"?x": from_ids(x), "?y": from_ids(y)}
    allowed = {
        (a, b)
        for a, b in product(x, y)
        if {
            Kind.REACHED: (a, b) in tuples,
            Kind.ABSENT: (a, b) not in tuples,
            Kind.DISTINCT: a != b,
        }[kind]
    }
    revised = {**domains, **revise(constraint, domains)}
    assert set(members(revised["?x"])) == {a for a, _ in allowed}
    assert set(members(revised["?y"])) == {b for _, b in allowed}
