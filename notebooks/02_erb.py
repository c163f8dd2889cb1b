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
# # 2. ERB: expert transitions in the replay buffer
#
# In notebook 1 plain MaxEntIRL crawled: its critic can only value a leftmost action after the
# policy has *taken* it, and on the paper's tree ($b = 10$) a learner that takes the first five
# leftmost actions is rare. Yet the demonstration shows those transitions plainly.
# **Expert replay bootstrapping** (ERB, Section 4, Algorithm 1) puts them in the learner's
# batches: every SAC batch $B_P$ is a fixed fraction of expert transitions $B_E$ and the rest
# learner transitions, with the total batch size unchanged,
#
# $$
# B_P = B_E \cup B_P .
# $$
#
# The critic's targets (Eq. 1, or Eq. 11 in the toy) and the policy step (Eq. 15) then run on the
# expert's states too, so the learner learns about the path without having to reach it first.

# %%
from toytree import course, course_curves, plots

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## What an ERB batch holds
#
# The recipe lives in one module, `toytree.recipes`, shared by the toy and by `mujoco_exp`.
# `erb_split` says how many expert and learner rows a batch gets; `erb_batch` samples them and
# marks the expert rows (EQB needs that mask, and the expert's next action, notebook 3).

# %%
import numpy as np

from toytree import ToyConfig, expert_return, recipes

print("a batch of 100 at fraction 0.5:", recipes.erb_split(100, 0.5), "(expert, learner)")
expert = {"state": np.array([0, 1, 11]), "next_expert_action": np.array([0, 0, 0])}
learner = {"state": np.array([3, 4, 5, 6, 7, 8])}
batch = recipes.erb_batch(
    expert, learner, batch_size=8, expert_fraction=0.25, rng=np.random.default_rng(0)
)
for key, values in batch.items():
    print(f"{key:20s}", values)

# %% [markdown]
# ## ERB against plain MaxEntIRL
#
# The paper's tree: $b = 10$, 6 decisions, $\eta_\pi = 10^{-3}$, 5 seeds (mean and one standard
# deviation). The table under the figure gives the numbers behind it: the final true return
# and how many iterations each method needs to reach 50% and 70% of the expert's return.

# %%
SEEDS = course.sized(5, 2)
base = ToyConfig(iterations=course.sized(300, 30))
fig, table = plots.comparison_drawing(
    base, ["maxentirl", "erb"], SEEDS, "b = 10, $\\eta_\\pi = 10^{-3}$"
)
course.show(fig)

# %%
from IPython.display import HTML

HTML(table)

# %% [markdown]
# With ERB the critic sees the expert's transitions from the first batch on, so $Q(s, \text{left})$
# rises along the whole path at once, and the policy step pulls the policy left at every level
# of the path in parallel. MaxEntIRL has to wait for the policy to stumble onto each level.
#
# ## The expert fraction
#
# The paper uses half expert and half learner transitions and, in its MuJoCo ablation
# (Appendix C), found 25%, 50% and 75% alike and both extremes worse. Move the slider: the curve
# is ERB at that fraction, against MaxEntIRL. At 0 the two are *the same learner* (the batch holds
# no expert row; the next cell checks it bit for bit).

# %%
import ipywidgets as widgets

FRACTIONS = course.sized([0.0, 0.1, 0.25, 0.5, 0.75, 1.0], [0.0, 0.5, 1.0])


def fraction_config(fraction: float) -> ToyConfig:
    return base.with_(expert_fraction=fraction)


course.precompute(FRACTIONS, lambda f: course_curves.curves(fraction_config(f), "erb", SEEDS))
fraction_panel = course.SliderPanel(
    widgets.SelectionSlider(options=FRACTIONS, value=0.5, description="expert fraction"),
    lambda f: plots.curves_drawing(
        {
            "maxentirl": course_curves.curves(base, "maxentirl", SEEDS),
            "erb": course_curves.curves(fraction_config(f), "erb", SEEDS),
        },
        expert_return(base),
        f"ERB with {f:.0%} expert transitions",
    ),
)
fraction_panel

# %%
same = np.array_equal(
    course_curves.curves(fraction_config(0.0), "erb", SEEDS),
    course_curves.curves(base, "maxentirl", SEEDS),
)
print("ERB at fraction 0 is MaxEntIRL, bit for bit:", same)
for f in FRACTIONS:
    final = course_curves.curves(fraction_config(f), "erb", SEEDS)[:, -1]
    print(f"expert fraction {f:4.2f}: final return {final.mean():.2f} +- {final.std():.2f}")

# %% [markdown]
# **Look at fraction 1.** In this tabular toy, a batch of expert transitions only is not worse:
# it is the fastest. The paper explains its MuJoCo result with the missing "normalising force":
# without learner samples nothing lowers the critic's values on non-expert states, and with a
# neural network those values float up with the expert's. A *table* does not generalise: a state
# the batch never holds keeps its initial value, so the toy cannot show that failure. What the
# learner transitions still bring here shows up once the learner leaves the path, which the
# shaky hands of notebook 4 make it do.

# %% tags=["remove-cell"]
# A self-check for whoever runs the notebook (left out of the book): redraw times, and the
# slider put back where the text left it.
start = fraction_panel.slider.value
fraction_panel.slider.value = FRACTIONS[-1]
fraction_panel.slider.value = FRACTIONS[1]
fraction_panel.slider.value = start
print(f"slowest redraw so far: {max(fraction_panel.redraw_seconds):.3f} s")

# %% [markdown]
# ## Try this
#
# 1. Rerun the notebook with `base = ToyConfig(shaky=0.2, parent_action=True, ...)` (the
#    learner slips off the path and can climb back) and move the slider again: is fraction 1
#    still the fastest once the learner's own states matter?
# 2. Change `base` to `policy_lr=1e-4`. ERB's head start shrinks: why does a slow policy hurt
#    ERB even though the critic already sees the expert's transitions? (Notebook 3 answers.)
# 3. `ToyConfig.policy_on_expert_states=False` updates the policy on the learner rows of the
#    batch only. Which part of ERB's gain comes from the critic and which from the actor?
