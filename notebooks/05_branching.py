# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     notebook_metadata_filter: -jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 5. The branching factor: harder exploration
#
# The paper runs its toy with branching factor $b = 10$ and $b = 15$ (Section 6, Figure 3,
# bottom row). More actions per node means sparser reward: a uniformly random learner stays on
# the path for $k$ steps with probability $b^{-k}$. Exploration gets exponentially harder, and
# the recipes, which replace exploration by the expert's transitions, should gain more.

# %%
from toytree import course, course_curves, plots

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## How rare the path is
#
# The expected number of uniformly random episodes until one walks the whole path is $b^d$;
# the tree's size (in heap layout, internal nodes $\sum_{k<d} b^k$) grows just as fast. The
# learner's tables only grow with the states it actually visits.

# %%
from toytree import TreeMDP

for b in (2, 3, 5, 10, 15):
    tree = TreeMDP(branching=b, depth=6)
    print(
        f"b = {b:2d}: {tree.n_internal:>9,d} inner nodes, "
        f"a random walk completes the path once in {b**6:>10,d} episodes"
    )

# %% [markdown]
# ## The slider: branching factor
#
# MaxEntIRL, ERB and ERB+EQB at $\eta_\pi = 10^{-3}$, 5 seeds each. Move the slider from $b = 2$
# (almost no exploration problem) to $b = 15$ (the paper's hard case). Watch MaxEntIRL fall off
# first and furthest: it has to find every leftmost action itself.

# %%
import ipywidgets as widgets
import numpy as np

from toytree import ToyConfig

SEEDS = course.sized(5, 2)
METHODS = ["maxentirl", "erb", "erb+eqb"]
BRANCHINGS = course.sized([2, 3, 5, 10, 15], [3, 15])
base = ToyConfig(iterations=course.sized(300, 30))


def branching_config(b: int) -> ToyConfig:
    return base.with_(branching=b)


course.precompute(
    BRANCHINGS, lambda b: course_curves.method_curves(branching_config(b), METHODS, SEEDS)
)
branching_panel = course.SliderPanel(
    widgets.SelectionSlider(options=BRANCHINGS, value=BRANCHINGS[-1], description="branching"),
    lambda b: plots.comparison_drawing(
        branching_config(b), METHODS, SEEDS, f"b = {b}, $\\eta_\\pi = 10^{{-3}}$"
    ),
)
branching_panel

# %% [markdown]
# ## The gain over MaxEntIRL, by branching factor
#
# The paper's claim: the recipes gain more over MaxEntIRL when $b$ is larger. Here is the gain
# in final true return, and in the area under the curve (the mean return over all iterations,
# which also rewards getting there sooner).

# %%
gains = {}
for b in BRANCHINGS:
    runs = {m: course_curves.curves(branching_config(b), m, SEEDS) for m in METHODS}
    final = {m: c[:, -1].mean() for m, c in runs.items()}
    area = {m: c.mean() for m, c in runs.items()}
    gains[b] = {m: final[m] - final["maxentirl"] for m in ("erb", "erb+eqb")}
    print(
        f"b = {b:2d}: final return "
        + "  ".join(f"{m} {v:.2f}" for m, v in final.items())
        + " | mean over iterations "
        + "  ".join(f"{m} {v:.2f}" for m, v in area.items())
    )
for method in ("erb", "erb+eqb"):
    by_b = [gains[b][method] for b in BRANCHINGS]
    grows = bool(np.all(np.diff(by_b) >= 0))
    print(
        f"{method}: gain in final return over maxentirl by b "
        + ", ".join(f"{g:+.2f}" for g in by_b)
        + (" -> grows with b" if grows else " -> does not grow steadily with b")
    )

# %% tags=["remove-cell"]
# A self-check for whoever runs the notebook (left out of the book): redraw times, and the
# slider put back where the text left it.
start = branching_panel.slider.value
branching_panel.slider.value = BRANCHINGS[0]
branching_panel.slider.value = start
print(f"slowest redraw: {max(branching_panel.redraw_seconds):.3f} s")

# %% [markdown]
# ## Try this
#
# 1. Combine this notebook with notebook 3: at $b = 15$, set `policy_lr=1e-4`. Is EQB's
#    advantage over ERB bigger or smaller than at $b = 10$?
# 2. Make the tree deeper instead of wider (`depth=8`). Which hurts MaxEntIRL more: one more
#    level, or a larger $b$?
# 3. ERB's final return changes little between $b = 5$ and $b = 15$ while MaxEntIRL's
#    collapses. Find the reason in the ERB batch: which part of it does not get harder to fill
#    when $b$ grows?
