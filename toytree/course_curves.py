"""The course's learning curves, computed once and shared by its sliders, and their tables.

``curves`` is a cache, in memory and on disk (``cache_folder``): a slider callback reads it, so
moving a slider only plots, and a notebook opened again (a Voila page reloaded, a kernel
restarted) reads what an earlier run computed and computes only what is missing. A disk entry
is named by the configuration, the method, the seeds and ``code_fingerprint``, so a change to
the learner's code is never answered from an old entry. The summary table is the metric of the
paper's Tables 3, 1 and 4 (iterations to 50, 70 and 90% of the expert's return).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from toytree import ToyConfig, learning_curves
from toytree.levels import first_at_or_above

CACHE_ENV = "COURSE_CACHE"
# The modules that draw or narrate, whose edits cannot change a learning curve.
NOT_LEARNING = frozenset(
    {"cli.py", "course.py", "course_curves.py", "plots.py", "style.py", "voila_course.py"}
)


def cache_folder() -> Path:
    """Where ``curves`` keeps its disk entries: $COURSE_CACHE, or .cache/course-curves in the
    repository (ignored by git)."""
    folder = os.environ.get(CACHE_ENV, "")
    return Path(folder) if folder else Path(__file__).resolve().parents[1] / ".cache/course-curves"


@functools.cache
def code_fingerprint() -> str:
    """A hash of the toytree modules that compute learning curves (all but ``NOT_LEARNING``)."""
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        if path.name not in NOT_LEARNING:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def cache_path(config: ToyConfig, method: str, seeds: int) -> Path:
    """The disk entry of ``curves(config, method, seeds)``."""
    key = json.dumps(
        [dataclasses.asdict(config), method, seeds, code_fingerprint()], sort_keys=True, default=str
    )
    return cache_folder() / f"{method}-{hashlib.sha256(key.encode()).hexdigest()[:24]}.npy"


@functools.cache
def curves(config: ToyConfig, method: str, seeds: int) -> np.ndarray:
    """``learning_curves`` for seeds 0 .. seeds-1, computed once per (config, method, seeds):
    read from its disk entry (``cache_path``) when an earlier run wrote one, else computed and
    written there (atomically: a killed run leaves no half entry).

    The slider callbacks read this cache; the array is read-only because it is shared."""
    path = cache_path(config, method, seeds)
    try:
        result = np.load(path)
    except (OSError, ValueError):  # missing, or unreadable: computed again and rewritten
        result = learning_curves(config, method, range(seeds))
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        with open(partial, "wb") as out:
            np.save(out, result)
        os.replace(partial, path)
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
