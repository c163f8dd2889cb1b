"""The toy figures: the tree grid laid out like the paper's Figure 2, shaky hands, and the
course's drawings (learning curves with their table, the tree coloured by the learner, EQB's
meta-policy objective).

Figures are built with ``matplotlib.figure.Figure``, not pyplot, so importing this module never
changes the backend of a notebook that also plots on its own.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from toytree import course_curves, expert_return, meta_policy, recipes
from toytree.experiments import SHAKY_METHODS, TREE_METHODS, Curves
from toytree.style import EXPERT_STYLE, LABELS, cycle_style, finish, method_style

if TYPE_CHECKING:  # annotations only: the figures do not need the notebook runtime
    from toytree import Snapshot, ToyConfig, TrainResult, TreeMDP
    from toytree.course import Drawing

# A slider panel's figure, in inches: with the slider and the caption table it fits one
# 1280 x 720 screen at ``course.DISPLAY_DPI``.
PANEL_FIGSIZE = (8.0, 3.1)


def band(ax, curves: np.ndarray, method: str) -> None:
    """Mean over seeds with a shaded band of one standard deviation (as in the paper)."""
    mean, std = curves.mean(axis=0), curves.std(axis=0)
    x = np.arange(len(mean))
    style = method_style(method)
    ax.plot(x, mean, label=LABELS.get(method, method), lw=2.5, **style)
    ax.fill_between(x, mean - std, mean + std, color=style["color"], alpha=0.2, lw=0)


def tree_figure(curves: Curves, branchings, policy_lrs, expert: float, path: str) -> None:
    """Rows: branching factors; columns: eta_pi; one line per method."""
    fig = Figure(figsize=(4 * len(policy_lrs), 3.2 * len(branchings)))
    axes = fig.subplots(len(branchings), len(policy_lrs), sharex=True, sharey=True, squeeze=False)
    for row, b in enumerate(branchings):
        for col, lr in enumerate(policy_lrs):
            ax = axes[row, col]
            for method in TREE_METHODS:
                band(
                    ax,
                    curves.select(experiment="tree", branching=b, policy_lr=lr, method=method),
                    method,
                )
            ax.axhline(expert, lw=2, label="expert", **EXPERT_STYLE)
            ax.set_title(f"b = {b},  $\\eta_\\pi$ = {lr:g}")
            if row == len(branchings) - 1:
                ax.set_xlabel("iteration")
            if col == 0:
                ax.set_ylabel("return")
    axes[0, 0].legend(loc="lower right")
    save(fig, path)


def shaky_figure(curves: Curves, shaky: float, policy_lr: float, expert: float, path: str):
    """Shaky hands with the parent action: BC against the dynamics-aware methods."""
    fig = Figure(figsize=(5, 3.5))
    ax = fig.subplots()
    for method in SHAKY_METHODS:
        band(ax, curves.select(experiment="shaky", method=method), method)
    ax.axhline(expert, lw=2, label="expert (clean)", **EXPERT_STYLE)
    ax.set_title(f"shaky hands: p = {shaky:g}, parent action, $\\eta_\\pi$ = {policy_lr:g}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("return")
    ax.legend(loc="best")  # BC's plateau and MaxEntIRL's climb leave no fixed corner free
    save(fig, path)


def save(fig: Figure, path: str) -> None:
    """Write a figure of ``results/`` with the shared style's floors (``style.finish``)."""
    finish(fig).savefig(path, dpi=110)


# --------------------------------------------------------------------------------------------
# The course's learning curves: plotted beside their summary table
# --------------------------------------------------------------------------------------------


def plot_curves(ax: Axes, curve_sets: dict[str, np.ndarray], expert: float, title: str) -> None:
    """Mean true return per iteration with a band of one standard deviation over seeds, one line
    per method (``band``, as in the package's figures), and the expert's return
    dashed: the layout of the paper's toy figures."""
    for method, curve_set in curve_sets.items():
        band(ax, curve_set, method)
    ax.axhline(expert, linewidth=2, label="expert", **EXPERT_STYLE)
    ax.set_xlabel("iteration")
    ax.set_ylabel("true return")
    ax.set_ylim(-0.1, expert * 1.05 + 0.1)
    ax.set_title(title)
    ax.legend(loc="upper left")


def curves_drawing(curve_sets: dict[str, np.ndarray], expert: float, title: str) -> Drawing:
    """The curves of several methods (see ``plot_curves``) and their summary table."""
    fig = Figure(figsize=PANEL_FIGSIZE)
    plot_curves(fig.subplots(), curve_sets, expert, title)
    return fig, course_curves.curves_summary(curve_sets, expert)


def comparison_drawing(
    config: ToyConfig, methods: Sequence[str], seeds: int, title: str
) -> Drawing:
    """The cached curves of ``methods`` on one ``config``, drawn by ``curves_drawing``."""
    curve_sets = course_curves.method_curves(config, methods, seeds)
    return curves_drawing(curve_sets, expert_return(config), title)


# --------------------------------------------------------------------------------------------
# EQB's meta-policy (Section 5.1 and the appendix), for notebook 3
# --------------------------------------------------------------------------------------------


def meta_policy_figure(q_policy: float, q_gaps: Sequence[float], alpha: float) -> Figure:
    """The objective of Eq. 9 against w for a few gaps Q_m(s', a'_E) - Q_m(s', a~'), with the
    closed-form maximiser (Eq. 21) and value (Eq. 10) marked on each curve."""
    w = np.linspace(0.0, 1.0, 1001)[1:-1]
    fig = Figure(figsize=(6.5, 3.6))
    ax = fig.subplots()
    for k, gap in enumerate(q_gaps):
        q_expert = q_policy + gap
        (line,) = ax.plot(
            w,
            meta_policy.meta_policy_objective(w, q_policy, q_expert, alpha),
            label=f"$Q_m(s',a'_E) - Q_m(s',\\tilde a') = {gap:g}$",
            lw=2.5,
            **{**cycle_style(k), "marker": None},
        )
        w_star = float(recipes.eqb_mixing_weight(q_expert, q_policy, alpha))
        v_star = float(recipes.eqb_value(q_expert, q_policy, alpha))
        ax.plot([w_star], [v_star], "o", color=line.get_color())
    ax.set_xlabel("w, the probability of the policy's action $\\tilde a'$")
    ax.set_ylabel("meta-policy objective (Eq. 9)")
    ax.set_title("dots: closed-form $w$ (Eq. 21) and $V_{EQB}$ (Eq. 10)")
    ax.legend()
    return fig


# --------------------------------------------------------------------------------------------
# The tree, coloured by what the learner has learned
# --------------------------------------------------------------------------------------------

FULL_TREE_MAX_LEAVES = 243  # up to 3**5 leaves the whole tree is drawn; beyond, the spine
# Pale for low values, dark blue for high ones: the edges that matter stand out on white (a
# colormap ending in yellow, such as viridis, hides them on a projector).
HIGH_IS_DARK = "YlGnBu"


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
        cmap, vmin, vmax, label = HIGH_IS_DARK, 0.0, 1.0, "$\\pi(a|s)$"
        widths = 0.6 + 4.0 * values
    elif colour_by == "q":
        values = snapshot.values("q", parent)[np.arange(len(parent)), action]
        vmin, vmax = float(min(values.min(), 0.0)), float(max(values.max(), 1.0))
        cmap, label = HIGH_IS_DARK, "$Q(s,a)$"
        widths = np.full(len(values), 2.0)
    else:
        raise ValueError(f"colour_by must be 'policy' or 'q', got {colour_by!r}")
    if ax is None:
        fig = Figure(figsize=(7, 3.8))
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
        mec=EXPERT_STYLE["color"],
        mew=2,
        ms=9,
        label="expert's path",
    )
    ax.autoscale()
    ax.set_yticks(-np.arange(mdp.depth + 1), [f"level {k}" for k in range(mdp.depth + 1)])
    ax.set_xticks([])
    ax.set_title(f"iteration {snapshot.iteration}: edges coloured by {label}")
    ax.legend(loc="lower right")
    fig.colorbar(lines, ax=ax, label=label)
    return fig


def learning_tree_drawing(
    mdp: TreeMDP,
    result: TrainResult,
    iteration: int,
    colour_by: str = "policy",
    method: str = "maxentirl",
) -> Drawing:
    """The tree coloured by the learner at ``iteration`` (a snapshot of ``result``, trained with
    ``method``) beside its true-return curve, with the leftmost-action probabilities along the
    path as the caption."""
    fig = Figure(figsize=PANEL_FIGSIZE, layout="constrained")
    tree_ax, curve_ax = fig.subplots(1, 2, width_ratios=[1.6, 1])
    snapshot = result.snapshots[iteration]
    tree_picture(mdp, snapshot, colour_by, ax=tree_ax)
    curve_ax.plot(result.returns, lw=2.5, label=LABELS.get(method, method), **method_style(method))
    curve_ax.axvline(iteration, color="black", linewidth=2)
    curve_ax.axhline(mdp.depth, linewidth=2, label="expert", **EXPERT_STYLE)
    curve_ax.set_ylim(0, mdp.depth * 1.05)
    curve_ax.set_xlabel("iteration")
    curve_ax.set_ylabel("true return")
    curve_ax.set_title(f"return {result.returns[iteration]:.2f} at iteration {iteration}")
    curve_ax.legend()
    pi_left = snapshot.policy(mdp.first_node[: mdp.depth])[:, 0]
    levels = "".join(f"<td>{k}</td>" for k in range(mdp.depth))
    probabilities = "".join(f"<td>{p:.2f}</td>" for p in pi_left)
    caption = (
        f"<table class='course-path-policy'><tr><th>level of the path node</th>{levels}</tr>"
        f"<tr><th>&pi;(leftmost action | path node)</th>{probabilities}</tr></table>"
    )
    return fig, caption
