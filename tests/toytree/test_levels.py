"""``toytree.levels.first_at_or_above``: the one "first iteration at a level" of the project."""

import numpy as np

from mujoco_exp.results import first_reach, fmt_iters
from toytree.claims import show_t90, t90
from toytree.levels import counted, first_at_or_above


def test_first_iteration_at_or_above_and_never_is_nan():
    curves = np.array([[0.0, 1.0, 5.0, 9.0], [0.0, 9.0, 1.0, 9.0], [0.0, 1.0, 2.0, 3.0]])
    first = first_at_or_above(curves, 5.0)
    assert np.array_equal(first, [2.0, 1.0, np.nan], equal_nan=True)
    assert np.array_equal(
        first_at_or_above(curves, 5.0, start=1), [3.0, 2.0, np.nan], equal_nan=True
    )
    assert float(first_at_or_above(curves[0], 9.0)) == 3.0  # one curve: a number
    assert np.isnan(first_at_or_above(curves[2], 9.0))


def test_every_table_shows_never_as_before():
    curves = np.array([[0.0, 5.4, 5.5], [0.0, 0.1, 0.2]])  # 90% of 6 is 5.4
    assert t90(curves, 6.0).tolist() == [1.0, 3.0]  # claims: censored at budget + 1
    assert show_t90(t90(curves[1:], 6.0), 2) == ">2"
    assert first_reach(curves[0], 5.4) == 2.0 and np.isnan(first_reach(curves[1], 5.4))
    assert fmt_iters(first_reach(curves[1], 5.4), 3) == "> 3"


def test_never_counts_as_one_more_than_the_iterations_run_in_means():
    assert counted(np.array([2.0, np.nan]), 10).tolist() == [2.0, 11.0]
    assert float(counted(np.nan, 60)) == 61.0
