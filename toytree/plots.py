"""The toy figures: the tree grid laid out like the paper's Figure 3, and shaky hands.

Figures are built with ``matplotlib.figure.Figure``, not pyplot, so importing this module never
changes the backend of a notebook that also plots on its own.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from toytree.experiments import SHAKY_METHODS, TREE_METHODS, Curves

COLORS = {"maxentirl": "tab:blue", "erb": "tab:orange", "erb+eqb": "tab:green", "bc": "tab:red"}
LABELS = {"maxentirl": "MaxEntIRL", "erb": "ERB", "erb+eqb": "ERB+EQB", "bc": "BC"}


def band(ax, curves: np.ndarray, method: str) -> None:
    """Mean over seeds with a shaded band of one standard deviation (as in the paper)."""
    mean, std = curves.mean(axis=0), curves.std(axis=0)
    x = np.arange(len(mean))
    ax.plot(x, mean, color=COLORS[method], label=LABELS[method], lw=1.5)
    ax.fill_between(x, mean - std, mean + std, color=COLORS[method], alpha=0.25, lw=0)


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
            ax.axhline(expert, color="gray", ls="--", lw=1, label="expert")
            ax.set_title(f"b = {b},  $\\eta_\\pi$ = {lr:g}")
            if row == len(branchings) - 1:
                ax.set_xlabel("iteration")
            if col == 0:
                ax.set_ylabel("return")
    axes[0, 0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    save(fig, path)


def shaky_figure(curves: Curves, shaky: float, policy_lr: float, expert: float, path: str):
    """Shaky hands with the parent action: BC against the dynamics-aware methods."""
    fig = Figure(figsize=(5, 3.5))
    ax = fig.subplots()
    for method in SHAKY_METHODS:
        band(ax, curves.select(experiment="shaky", method=method), method)
    ax.axhline(expert, color="gray", ls="--", lw=1, label="expert (clean)")
    ax.set_title(f"shaky hands: p = {shaky:g}, parent action, $\\eta_\\pi$ = {policy_lr:g}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("return")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    save(fig, path)


def save(fig: Figure, path: str) -> None:
    fig.savefig(path, dpi=110)
