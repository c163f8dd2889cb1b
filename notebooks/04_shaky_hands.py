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
# # 4. Shaky hands: behaviour cloning against dynamics-aware IRL
#
# Isn't ERB just behaviour cloning (BC) with extra steps? Section 4.1 answers with a variant of
# the tree where the **learner** has shaky hands: with probability 0.2 its executed action is a
# uniformly random one instead of its choice, and one extra action climbs back to the parent, so
# a learner knocked off the path can recover. The expert's demonstrations stay clean.
#
# BC copies the expert's actions on the expert's states and knows nothing anywhere else, so once
# the shaky hands push it off the path it wanders. IRL learns from the learner's own rollouts
# too, in the real dynamics: its critic finds out that climbing back is worth something.

# %%
from toytree import course, course_curves, plots

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## The dynamics
#
# Action $b$ (here 10) is "go to the parent" (at the root it stays). With `shaky=0.2` the hands
# replace the chosen action by a uniform one, the chosen one included, so an action goes wrong
# with probability $0.2 \cdot (1 - 1/(b+1))$. We measure it:

# %%
import numpy as np

from toytree import ToyConfig, TreeMDP, train

shaky_tree = TreeMDP(branching=10, depth=6, shaky=0.2, parent_action=True)
shaky_tree.reset(seed=0)
slips, steps = 0, 0
for _ in range(course.sized(2000, 200)):
    shaky_tree.reset()
    done = False
    while not done:
        _, _, terminated, truncated, info = shaky_tree.step(0)  # always choose leftmost
        slips += info["executed_action"] != 0
        steps += 1
        done = terminated or truncated
print(
    f"slipped on {slips / steps:.3f} of {steps} steps "
    f"(expected {0.2 * (1 - 1 / shaky_tree.n_actions):.3f})"
)

# %% [markdown]
# Even a learner that always *chooses* left reaches the bottom of the path only if it does not
# slip six times in a row, or if it climbs back after a slip. The true return with the parent
# action pays each level of the path once per episode (going up and down cannot farm reward), so
# the best return is still 6.
#
# ## Four learners under shaky hands
#
# Behaviour cloning, MaxEntIRL, ERB and ERB+EQB, 5 seeds each, with the paper's 20% shaky hands.
# With the parent action the return is a Monte-Carlo estimate (100 episodes per evaluation).
# $\eta_\pi = 10^{-2}$: this experiment is about covariate shift, not about a slow optimiser.

# %%
from IPython.display import HTML

SEEDS = course.sized(5, 2)
METHODS = ["bc", "maxentirl", "erb", "erb+eqb"]
base = ToyConfig(
    shaky=0.2,
    parent_action=True,
    policy_lr=1e-2,
    iterations=course.sized(300, 30),
    eval_episodes=course.sized(100, 20),
)
fig, table = plots.comparison_drawing(base, METHODS, SEEDS, "shaky hands 0.2, b = 10")
course.show(fig)

# %%
HTML(table)

# %% [markdown]
# ## Does the paper's claim hold here?
#
# The paper's Figure 1 (right) shows BC plateauing below ERB and ERB+EQB under shaky hands. The
# next cell checks that claim on the curves above, with the plateau measured as claim (d) of
# `python -m toytree claims` measures it (the mean return over the last 10% of the iterations),
# and prints what it finds: this course reports what the package measures, whichever way it goes.

# %%
from toytree.claims import plateau as plateau_of

plateau = {m: plateau_of(course_curves.curves(base, m, SEEDS)) for m in METHODS}
for method, values in plateau.items():
    print(f"{method:10s} plateau {values.mean():.2f} +- {values.std():.2f}")
holds = all(plateau["bc"].mean() < plateau[m].mean() for m in ("erb", "erb+eqb"))
print("claim: BC plateaus below ERB and ERB+EQB ->", "HOLDS" if holds else "DOES NOT HOLD here")

# %% [markdown]
# ## What each learner does off the path, and at the end of it
#
# Two places tell the learners apart. **Off the path**, at a child of a path node where a slip
# lands the learner, the right move is to climb back (action $b$). BC never trained on such a
# state, so its policy there is still uniform, $1/(b+1) \approx 0.09$; the IRL learners have
# visited those states in their own rollouts. **At the last path node** the expert takes the last
# leftmost action, into a leaf. Here the leaf is *absorbing*, as in f-IRL's MuJoCo setup: the
# episode runs on to the time limit, the learner stays at the leaf, and the leaf's learned
# reward (high: the expert's demonstration sits there until the end) counts on every remaining
# step (`ToyConfig.absorbing_leaf`). The cell prints, for each learner, how often it climbs back
# and how often it takes the leftmost action along the path.

# %%
iterations = base.iterations
off_path = shaky_tree.first_node[1 : base.depth] + 1  # the second child of each path node
last = shaky_tree.first_node[base.depth - 1]  # the path node just above the leaves
for method in METHODS:
    snapshot = train(base, method, seed=0, snapshot_iterations=(iterations,)).snapshots[iterations]
    climb = snapshot.policy(off_path)[:, shaky_tree.branching]
    left = snapshot.policy(shaky_tree.first_node[: base.depth])[:, 0]
    q_left, q_up = snapshot.values("q", [last])[0, [0, shaky_tree.branching]]
    print(
        f"{method:10s} P(climb back | off the path) {np.round(climb, 2)}\n"
        f"{'':10s} P(left | on the path)        {np.round(left, 2)}\n"
        f"{'':10s} at the last path node: Q(left) {q_left:.2f}, Q(climb back) {q_up:.2f}"
    )

# %% [markdown]
# ### The paper vs this toy: what a terminal leaf does
#
# The paper does not say whether a leaf ends the episode under shaky hands. If it does
# (`absorbing_leaf=False`), the IRL learners stop short of the last reward: with the entropy
# weight $\alpha = 1$ every step that is not the last earns an entropy bonus, so under their own
# learned reward climbing back up at the last path node is worth more than finishing (the soft
# optimum; the hard optimum goes down). `diagnostics/shaky_hands.py` measures it at 1000
# iterations; the cell compares the two conventions for ERB on this notebook's budget.

# %%
terminal = base.with_(absorbing_leaf=False)
for name, config in (("absorbing leaf", base), ("terminal leaf", terminal)):
    snapshot = train(config, "erb", seed=0, snapshot_iterations=(iterations,)).snapshots[iterations]
    erb_plateau = plateau_of(course_curves.curves(config, "erb", SEEDS)).mean()
    bc_plateau = plateau_of(course_curves.curves(config, "bc", SEEDS)).mean()
    print(
        f"{name:15s} ERB: P(left | last path node) {snapshot.policy([last])[0, 0]:.2f}, "
        f"plateau {erb_plateau:.2f} (BC {bc_plateau:.2f})"
    )

# %% [markdown]
# ## The slider: how shaky
#
# At 0 there is no covariate shift: BC only has to copy six actions and does. Move right and
# watch two things: how fast BC's curve drops with every slip it cannot recover from, and whether
# the IRL learners, which can learn the recovery, lose less. The table after the slider has the
# final returns at every position.

# %%
import ipywidgets as widgets

SHAKY = course.sized([0.0, 0.1, 0.2, 0.3, 0.4], [0.0, 0.2])


def shaky_config(shaky: float) -> ToyConfig:
    return base.with_(shaky=shaky)


course.precompute(SHAKY, lambda p: course_curves.method_curves(shaky_config(p), METHODS, SEEDS))
shaky_panel = course.SliderPanel(
    widgets.SelectionSlider(options=SHAKY, value=0.2, description="shaky"),
    lambda p: plots.comparison_drawing(
        shaky_config(p), METHODS, SEEDS, f"shaky hands {p:.1f}, b = 10"
    ),
)
shaky_panel

# %%
for p in SHAKY:
    finals = {m: course_curves.curves(shaky_config(p), m, SEEDS)[:, -1].mean() for m in METHODS}
    print(f"shaky {p:.1f}: " + "  ".join(f"{m} {v:.2f}" for m, v in finals.items()))

# %% tags=["remove-cell"]
# A self-check for whoever runs the notebook (left out of the book): redraw times, and the
# slider put back where the text left it.
start = shaky_panel.slider.value
shaky_panel.slider.value = SHAKY[-1]
shaky_panel.slider.value = SHAKY[0]
shaky_panel.slider.value = start
print(f"slowest redraw: {max(shaky_panel.redraw_seconds):.3f} s")

# %% [markdown]
# ## Try this
#
# 1. Turn off the parent action (`parent_action=False`): nobody can recover now. Does BC still
#    lose to IRL, and why (or why not)?
# 2. BC's policy on the path is better than the IRL learners' early on. Plot the first 50
#    iterations: which method is ahead, and when does the order change?
# 3. Give BC a slower learning rate (`policy_lr=1e-3`). Is BC's plateau a matter of speed?
# 4. `ToyConfig(parent_return="final")` scores an episode by where it *ends* on the path instead
#    of the deepest level it reached. Which learners does that change, and why?
