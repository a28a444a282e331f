from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from services.bench.stats import percentile


def test_no_samples_no_percentile():
    assert percentile([], 50) is None


@pytest.mark.parametrize(("q", "expected"), [(0, 1.0), (50, 2.5), (95, 3.85), (100, 4.0)])
def test_interpolates_between_ranks(q, expected):
    assert percentile([4.0, 1.0, 3.0, 2.0], q) == pytest.approx(expected)


@given(st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=50), st.floats(0, 100))
def test_agrees_with_numpy(samples, q):
    assert percentile(samples, q) == pytest.approx(np.percentile(samples, q), abs=1e-6)


def test_rejects_a_percentile_outside_0_100():
    with pytest.raises(ValueError, match="101"):
        percentile([1.0], 101)
