"""Interval estimates: hand-computed IQM and probability of improvement, scipy's bootstrap."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from toytree.stats import interval, iqm, probability_of_improvement, seed_interval, show


def test_iqm_by_hand():
    # 8 scores, sorted -50, 1, 2, 3, 4, 5, 6, 100: the middle 4 (2, 3, 4, 5) are kept
    assert iqm(np.array([100.0, 1, 2, 3, 4, 5, 6, -50])) == pytest.approx(3.5)
    assert iqm(np.array([2.0, 4.0])) == 3.0


def test_probability_of_improvement_by_hand():
    # pairs: 3>1, 3>2, 3=3 (half), 0<1, 0<2, 0<3 -> (2 + 0.5) / 6
    assert probability_of_improvement(np.array([3.0, 0.0]), np.array([1.0, 2.0, 3.0])) == (
        pytest.approx(2.5 / 6)
    )


@given(
    st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=6),
    st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=6),
)
def test_probability_of_improvement_is_complementary(x, y):
    p = probability_of_improvement(np.array(x), np.array(y))
    q = probability_of_improvement(np.array(y), np.array(x))
    assert 0.0 <= p <= 1.0 and p + q == pytest.approx(1.0)


def test_interval_contains_the_estimate_and_is_nan_for_one_seed():
    x = np.array([0.2, 0.5, 0.9])
    lo, hi = interval((x,), iqm)
    assert lo <= iqm(x) <= hi and lo >= 0.2 and hi <= 0.9
    assert np.isnan(interval((x[:1],), iqm)[0])
    assert show(0.5, float("nan"), float("nan")) == "0.50"
    assert show(0.5, 0.25, 0.75) == "0.50 [0.25, 0.75]"


def test_seed_interval_resamples_whole_seeds():
    curves = np.array([[1.0, 9.0], [1.0, 1.0]])
    lo, hi = seed_interval(2, lambda idx: float(curves[idx].mean(0)[1]))
    assert (lo, hi) == (1.0, 9.0)  # resamples of both seeds: 1, 5 or 9
