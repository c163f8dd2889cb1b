"""The first iteration at which a learning curve reaches a level: the metric of the paper's
Tables 3, 1 and 4 (50, 70 and 90%).

One function for the toy (claims' T90, the course's tables) and for MuJoCo
(``mujoco_exp.results``), with the project's one representation of "never reached": NaN, beside
the iterations run (a curve's length says how many). How a table shows "never" (">1000",
"> 60") stays with the table; where a mean, a ratio or a bootstrap interval needs a number,
``counted`` makes it one more than the iterations run.
"""

from __future__ import annotations

import numpy as np


def first_at_or_above(curves: np.ndarray, level: float, start: int = 0) -> np.ndarray:
    """Per curve (the last axis: iterations ``start``, ``start + 1``, ...), the first iteration
    whose value is ``>= level``, as a float; NaN where no iteration is.

    ``start`` is the iteration number of the first entry: 0 for toytree curves (entry 0 is
    before learning), 1 for metrics.csv rows (row 1 is after the first iteration). A 1-D curve
    gives a 0-d array (``float()`` of it is the number).
    """
    reached = np.asarray(curves) >= level
    first = (reached.argmax(axis=-1) + start).astype(np.float64)
    return np.where(reached.any(axis=-1), first, np.nan)


def counted(first: np.ndarray | float, last: int) -> np.ndarray:
    """``first`` (``first_at_or_above``'s) with never (NaN) counted as ``last + 1``, one more
    than the last iteration run: a curve that never gets there is slower than every one that
    does, the convention of claims' T90 means and ratios and of the report's intervals."""
    return np.where(np.isnan(first), last + 1.0, first)
