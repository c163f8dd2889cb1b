"""What the course notebooks call: the smoke switch, slider panels, cached curves and figures.

The notebooks in ``notebooks/`` only narrate and call these functions, so every figure a student
sees comes from the package and is the one the tests check. Matplotlib figures are rendered to
PNG here (no inline backend needed), which makes a redraw a plain, timeable function call.
"""

from __future__ import annotations

import base64
import functools
import io
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from toytree import (
    Snapshot,
    ToyConfig,
    TrainResult,
    TreeMDP,
    expert_return,
    learning_curves,
    recipes,
)
from toytree.levels import first_at_or_above
from toytree.plots import band

SMOKE_ENV = "COURSE_SMOKE"


def repo_root() -> Path:
    """The repository's root folder (the package is installed editable from it)."""
    return Path(__file__).resolve().parents[1]


def smoke_mode() -> bool:
    """True when the environment variable COURSE_SMOKE is set to a non-empty value other than 0.

    The tests and the book's CI build set it to run every notebook at a tiny size.
    """
    return os.environ.get(SMOKE_ENV, "") not in ("", "0")


def sized(full: Any, smoke: Any) -> Any:
    """``full`` normally, ``smoke`` in smoke mode: one place per notebook knob that differs."""
    return smoke if smoke_mode() else full


def figure_png(fig: Figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes (figures here are plain ``Figure`` objects, outside pyplot, so
    no backend is involved and nothing is left open)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)  # fixed margins: a tight bbox doubles the time
    return buffer.getvalue()


def show(fig: Figure) -> Any:
    """Display a figure as a PNG in a notebook (the same picture the book and tests see)."""
    from IPython.display import Image

    return Image(figure_png(fig))


def precompute(values: Sequence[Any], compute: Callable[[Any], Any]) -> None:
    """Run ``compute`` (a cached function) once for each slider position, with a progress bar,
    so that moving the slider later only plots."""
    from tqdm import tqdm  # the text bar: it goes to stderr, which the book leaves out

    for value in tqdm(values, desc="precomputing slider positions", leave=False):
        compute(value)


Drawing = tuple[Figure, str]  # a figure and an HTML caption with the numbers behind it


class SliderPanel:
    """A slider, the figure it redraws and a caption, for a lecturer moving it on a projector.

    ``draw(value)`` returns a matplotlib figure and a caption (HTML); it should read cached
    results (``precompute`` fills the cache for every slider position first), so a redraw only
    plots. The slider uses ``continuous_update=False``: the figure is redrawn once, when the
    handle is released. Each redraw's wall time is appended to ``redraw_seconds``.

    Displayed in JupyterLab or Voila it is the live widget; anywhere without a widget manager
    (the book, GitHub) it shows a PNG of the figure at the slider's first value.
    """

    def __init__(self, slider: Any, draw: Callable[[Any], Drawing]) -> None:
        import ipywidgets as widgets  # imported here: the package itself does not need widgets

        self.slider = slider
        self.slider.continuous_update = False
        self.draw = draw
        self.redraw_seconds: list[float] = []
        self.image = widgets.Image(format="png")
        self.caption = widgets.HTML()
        self.widget = widgets.VBox([self.slider, self.image, self.caption])
        self.widget.add_class("course-slider-panel")
        self.slider.observe(self._on_change, names="value")
        self.redraw()

    def redraw(self) -> None:
        """Draw the figure for the slider's current value and show it."""
        start = time.perf_counter()
        fig, caption = self.draw(self.slider.value)
        self.image.value = figure_png(fig)
        self.caption.value = caption
        self.redraw_seconds.append(time.perf_counter() - start)

    def _on_change(self, change: dict) -> None:
        self.redraw()

    def _repr_mimebundle_(self, **kwargs: Any) -> dict:
        bundle = self.widget._repr_mimebundle_(**kwargs)
        png = base64.b64encode(self.image.value).decode("ascii")
        bundle["image/png"] = png
        bundle["text/html"] = (
            f"<div class='course-slider-panel-static'><img alt='figure' "
            f"src='data:image/png;base64,{png}'/>{self.caption.value}</div>"
        )
        return bundle


# --------------------------------------------------------------------------------------------
# EQB's meta-policy (Section 5.1 and the appendix), for notebook 3
# --------------------------------------------------------------------------------------------


def meta_policy_objective(
    w: np.ndarray,
    q_policy: float,
    q_expert: float,
    alpha: float,
    logp_policy: float = 0.0,
    logp_expert: float = 0.0,
) -> np.ndarray:
    """The entropy-regularised value of the meta-policy that plays the policy's action a~' with
    probability w and the expert's a'_E with 1 - w: the bracket of Eq. 9,

        w (Q_m(s, a~') - alpha log w) + (1 - w) (Q_m(s, a'_E) - alpha log(1 - w)),

    and with ``logp_policy``/``logp_expert`` (log pi of the two actions) the bracket of Eq. 19,
    which keeps the continuous-density terms - alpha log pi(.|s).
    """
    w = np.asarray(w, dtype=np.float64)
    soft_policy = q_policy - alpha * logp_policy
    soft_expert = q_expert - alpha * logp_expert
    return w * (soft_policy - alpha * np.log(w)) + (1 - w) * (soft_expert - alpha * np.log1p(-w))


def brute_force_meta_value(
    q_policy: float, q_expert: float, alpha: float, n_grid: int = 200_001, **logps: float
) -> tuple[float, float]:
    """max over w of ``meta_policy_objective`` on a grid of w in (0, 1): (best w, its value).

    The check of the closed forms (Eq. 10 and 21, 22) by brute force, with no calculus."""
    w = np.linspace(0.0, 1.0, n_grid)[1:-1]
    values = meta_policy_objective(w, q_policy, q_expert, alpha, **logps)
    best = int(np.argmax(values))
    return float(w[best]), float(values[best])


def meta_policy_figure(q_policy: float, q_gaps: Sequence[float], alpha: float) -> Figure:
    """The objective of Eq. 9 against w for a few gaps Q_m(s', a'_E) - Q_m(s', a~'), with the
    closed-form maximiser (Eq. 21) and value (Eq. 10) marked on each curve."""
    w = np.linspace(0.0, 1.0, 1001)[1:-1]
    fig = Figure(figsize=(6.5, 3.6))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.14, top=0.91)
    ax = fig.subplots()
    for gap in q_gaps:
        q_expert = q_policy + gap
        (line,) = ax.plot(
            w,
            meta_policy_objective(w, q_policy, q_expert, alpha),
            label=f"$Q_m(s',a'_E) - Q_m(s',\\tilde a') = {gap:g}$",
        )
        w_star = float(recipes.eqb_mixing_weight(q_expert, q_policy, alpha))
        v_star = float(recipes.eqb_value(q_expert, q_policy, alpha))
        ax.plot([w_star], [v_star], "o", color=line.get_color())
    ax.set_xlabel("w, the probability of the policy's action $\\tilde a'$")
    ax.set_ylabel("meta-policy objective (Eq. 9)")
    ax.set_title("dots: closed-form $w$ (Eq. 21) and $V_{EQB}$ (Eq. 10)")
    ax.legend(fontsize=8)
    return fig


# --------------------------------------------------------------------------------------------
# Learning curves: cached, plotted, summarised
# --------------------------------------------------------------------------------------------


@functools.cache
def curves(config: ToyConfig, method: str, seeds: int) -> np.ndarray:
    """``learning_curves`` for seeds 0 .. seeds-1, computed once per (config, method, seeds).

    The slider callbacks read this cache; the array is read-only because it is shared."""
    result = learning_curves(config, method, range(seeds))
    result.setflags(write=False)
    return result


def iterations_to(curve_set: np.ndarray, level: float) -> np.ndarray:
    """Per seed, the first iteration whose return is at least ``level``; NaN if none is."""
    reached = curve_set >= level
    first = reached.argmax(axis=1).astype(np.float64)
    first[~reached.any(axis=1)] = np.nan
    return first


def _iterations_text(first: np.ndarray, last_iteration: int) -> str:
    """Mean iterations over seeds, or "> last" when a seed never got there (as in the paper)."""
    if np.isnan(first).any():
        return f"&gt; {last_iteration}"
    return f"{first.mean():.0f} &plusmn; {first.std():.0f}"


def curves_summary(
    curve_sets: dict[str, np.ndarray], expert: float, fractions: Sequence[float] = (0.5, 0.7)
) -> str:
    """An HTML table: per method, the final return (mean and std over seeds) and the iterations
    to reach each of ``fractions`` of the expert's return (the paper's Tables 2-4 metric)."""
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


def plot_curves(ax: Axes, curve_sets: dict[str, np.ndarray], expert: float, title: str) -> None:
    """Mean true return per iteration with a band of one standard deviation over seeds, one line
    per method (``toytree.plots.band``, as in the package's figures), and the expert's return
    dashed: the layout of the paper's toy figures."""
    for method, curve_set in curve_sets.items():
        band(ax, curve_set, method)
    ax.axhline(expert, color="grey", linestyle="--", linewidth=1, label="expert")
    ax.set_xlabel("iteration")
    ax.set_ylabel("true return")
    ax.set_ylim(-0.1, expert * 1.05 + 0.1)
    ax.set_title(title)
    ax.legend(fontsize=8, loc="upper left")


def method_curves(config: ToyConfig, methods: Sequence[str], seeds: int) -> dict[str, np.ndarray]:
    return {method: curves(config, method, seeds) for method in methods}


def curves_drawing(curve_sets: dict[str, np.ndarray], expert: float, title: str) -> Drawing:
    """The curves of several methods (see ``plot_curves``) and their summary table."""
    fig = Figure(figsize=(7, 3.8))
    fig.subplots_adjust(left=0.09, right=0.97, bottom=0.13, top=0.91)
    plot_curves(fig.subplots(), curve_sets, expert, title)
    return fig, curves_summary(curve_sets, expert)


def comparison_drawing(
    config: ToyConfig, methods: Sequence[str], seeds: int, title: str
) -> Drawing:
    """The cached curves of ``methods`` on one ``config``, drawn by ``curves_drawing``."""
    return curves_drawing(method_curves(config, methods, seeds), expert_return(config), title)


def slider_positions(slider: Any) -> list[Any]:
    """Every value a slider of the course can take (its options, or its log-scale steps)."""
    if hasattr(slider, "options"):
        return list(slider.options)
    return log_slider_positions(slider)


def log_slider_positions(slider: Any) -> list[float]:
    """Every value a FloatLogSlider can take, in the slider's own arithmetic."""
    n = int(round((slider.max - slider.min) / slider.step))
    return [snap_log(slider.base ** (slider.min + k * slider.step), slider) for k in range(n + 1)]


def snap_log(value: float, slider: Any) -> float:
    """The canonical value of a log-slider position, so that the browser's and Python's
    floating-point powers hit the same cache entry."""
    k = round((math.log(value, slider.base) - slider.min) / slider.step)
    return float(f"{slider.base ** (slider.min + k * slider.step):.6g}")


# --------------------------------------------------------------------------------------------
# The tree, coloured by what the learner has learned
# --------------------------------------------------------------------------------------------

FULL_TREE_MAX_LEAVES = 243  # up to 3**5 leaves the whole tree is drawn; beyond, the spine


def tree_edges(mdp: TreeMDP) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(parent node, action, parent xy, child xy) of every edge drawn for ``mdp``.

    A small tree is drawn whole, each node above the middle of its leaves. A large one (the
    paper's b = 10 has a million leaves) is drawn as its spine: the leftmost path in column 0,
    and at each level the b children of the path node in a row, so every decision the expert
    makes is one row of the picture. The parent action is not drawn.
    """
    b, depth = mdp.branching, mdp.depth
    if b**depth <= FULL_TREE_MAX_LEAVES:
        parents = np.arange(mdp.n_internal)
        levels = mdp.level(parents)
        x = (parents - mdp.first_node[levels] + 0.5) / float(b) ** levels
        parent = np.repeat(parents, b)
        action = np.tile(np.arange(b), len(parents))
        level = np.repeat(levels, b)
        child_x = b * (np.repeat(parents, b) - mdp.first_node[level]) + action + 0.5
        child_x = child_x / float(b) ** (level + 1)
        parent_xy = np.stack([np.repeat(x, b), -level], axis=1)
    else:
        parent = np.repeat(mdp.first_node[:depth], b)
        action = np.tile(np.arange(b), depth)
        level = np.repeat(np.arange(depth), b)
        child_x = action.astype(np.float64)
        parent_xy = np.stack([np.zeros_like(child_x), -level], axis=1)
    child_xy = np.stack([child_x, -(level + 1.0)], axis=1)
    return parent, action, parent_xy, child_xy


def tree_picture(
    mdp: TreeMDP, snapshot: Snapshot, colour_by: str = "policy", ax: Axes | None = None
) -> Figure:
    """The tree with each edge (s, a) coloured and thickened by the learner's pi(a|s)
    (``colour_by="policy"``) or coloured by Q(s, a) (``"q"``); the expert's path is circled."""
    from matplotlib.collections import LineCollection

    parent, action, parent_xy, child_xy = tree_edges(mdp)
    if colour_by == "policy":
        values = snapshot.policy(parent)[np.arange(len(parent)), action]
        cmap, vmin, vmax, label = "viridis", 0.0, 1.0, "$\\pi(a|s)$"
        widths = 0.6 + 4.0 * values
    elif colour_by == "q":
        values = snapshot.values("q", parent)[np.arange(len(parent)), action]
        vmin, vmax = float(min(values.min(), 0.0)), float(max(values.max(), 1.0))
        cmap, label = "magma", "$Q(s,a)$"
        widths = np.full(len(values), 2.0)
    else:
        raise ValueError(f"colour_by must be 'policy' or 'q', got {colour_by!r}")
    if ax is None:
        fig = Figure(figsize=(7, 3.8))
        fig.subplots_adjust(left=0.11, right=0.99, bottom=0.04, top=0.91)
        ax = fig.subplots()
    fig = ax.figure
    lines = LineCollection(
        np.stack([parent_xy, child_xy], axis=1), array=values, cmap=cmap, linewidths=widths
    )
    lines.set_clim(vmin, vmax)
    ax.add_collection(lines)
    path = np.isin(parent, mdp.first_node[: mdp.depth]) & (action == 0)
    ax.plot(
        *np.vstack([parent_xy[path][:1], child_xy[path]]).T,
        "o",
        mfc="none",
        mec="red",
        ms=7,
        label="expert's path",
    )
    ax.autoscale()
    ax.set_yticks(-np.arange(mdp.depth + 1), [f"level {k}" for k in range(mdp.depth + 1)])
    ax.set_xticks([])
    ax.set_title(f"iteration {snapshot.iteration}: edges coloured by {label}")
    ax.legend(fontsize=8, loc="lower right")
    fig.colorbar(lines, ax=ax, label=label)
    return fig


def learning_tree_drawing(
    mdp: TreeMDP, result: TrainResult, iteration: int, colour_by: str = "policy"
) -> Drawing:
    """The tree coloured by the learner at ``iteration`` (a snapshot of ``result``) beside its
    true-return curve, with the leftmost-action probabilities along the path as the caption."""
    fig = Figure(figsize=(11, 3.8))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.13, top=0.91, wspace=0.2)
    tree_ax, curve_ax = fig.subplots(1, 2, width_ratios=[1.6, 1])
    snapshot = result.snapshots[iteration]
    tree_picture(mdp, snapshot, colour_by, ax=tree_ax)
    curve_ax.plot(result.returns, color="tab:green")
    curve_ax.axvline(iteration, color="black", linewidth=1)
    curve_ax.axhline(mdp.depth, color="grey", linestyle="--", linewidth=1, label="expert")
    curve_ax.set_ylim(0, mdp.depth * 1.05)
    curve_ax.set_xlabel("iteration")
    curve_ax.set_ylabel("true return")
    curve_ax.set_title(f"return {result.returns[iteration]:.2f} at iteration {iteration}")
    curve_ax.legend(fontsize=8)
    pi_left = snapshot.policy(mdp.first_node[: mdp.depth])[:, 0]
    probabilities = ", ".join(f"{p:.2f}" for p in pi_left)
    caption = f"&pi;(leftmost | path node), level 0 to {mdp.depth - 1}: {probabilities}"
    return fig, caption
