"""The course's learning curves, computed once and shared by its sliders, and their tables.

``curves`` is a cache: a slider callback reads it, so moving a slider only plots. The summary
table is the metric of the paper's Tables 3, 1 and 4 (iterations to 50, 70 and 90% of the
expert's return).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from toytree import ToyConfig, learning_curves
from toytree.levels import first_at_or_above


@functools.cache
def curves(config: ToyConfig, method: str, seeds: int) -> np.ndarray:
    """``learning_curves`` for seeds 0 .. seeds-1, computed once per (config, method, seeds).

    The slider callbacks read this cache; the array is read-only because it is shared."""
    result = learning_curves(config, method, range(seeds))
    result.setflags(write=False)
    return result


def method_curves(config: ToyConfig, methods: Sequence[str], seeds: int) -> dict[str, np.ndarray]:
    """The cached ``curves`` of each of ``methods`` on one ``config``, keyed by method."""
    return {method: curves(config, method, seeds) for method in methods}


def _iterations_text(first: np.ndarray, last_iteration: int) -> str:
    """Mean iterations over seeds, or "> last" when a seed never got there (as in the paper)."""
    if np.isnan(first).any():
        return f"&gt; {last_iteration}"
    return f"{first.mean():.0f} &plusmn; {first.std():.0f}"


def curves_summary(
    curve_sets: dict[str, np.ndarray], expert: float, fractions: Sequence[float] = (0.5, 0.7)
) -> str:
    """An HTML table: per method, the final return (mean and std over seeds) and the iterations
    to reach each of ``fractions`` of the expert's return (the metric of the paper's Tables 3, 1
    and 4, at 50, 70 and 90%)."""
    head = "".join(f"<th>iterations to {f:.0%} of expert</th>" for f in fractions)
    rows = []
    for method, curve_set in curve_sets.items():
        final, last = curve_set[:, -1], curve_set.shape[1] - 1
        cells = "".join(
            f"<td>{_iterations_text(first_at_or_above(curve_set, f * expert), last)}</td>"
            for f in fractions
        )
        rows.append(
            f"<tr><td>{method}</td><td>{final.mean():.2f} &plusmn; {final.std():.2f}</td>"
            f"{cells}</tr>"
        )
    return (
        f"<table class='course-summary'><tr><th>method</th><th>final return</th>{head}</tr>"
        f"{''.join(rows)}</table>"
    )
