# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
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
from toytree import course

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
print(f"slipped on {slips / steps:.3f} of {steps} steps "
      f"(expected {0.2 * (1 - 1 / shaky_tree.n_actions):.3f})")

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
base = ToyConfig(shaky=0.2, parent_action=True, policy_lr=1e-2,
                 iterations=course.sized(300, 30), eval_episodes=course.sized(100, 20))
fig, table = course.comparison_drawing(base, METHODS, SEEDS, "shaky hands 0.2, b = 10")
course.show(fig)

# %%
HTML(table)

# %% [markdown]
# ## Where BC goes wrong
#
# Look at a state BC has never seen: a child of a path node that is *not* on the path, where a
# slip lands the learner. The right move there is to climb back (action $b$). BC never trained
# on such a state, so its policy there is still the uniform one; the IRL learners have visited
# it in their own rollouts and learned to go up.

# %%
iterations = base.iterations
off_path = shaky_tree.first_node[1:base.depth] + 1  # the second child of each path node
for method in METHODS:
    snapshot = train(base, method, seed=0, snapshot_iterations=(iterations,)).snapshots[iterations]
    climb = snapshot.policy(off_path)[:, shaky_tree.branching]
    left = snapshot.policy(shaky_tree.first_node[: base.depth])[:, 0]
    print(f"{method:10s} P(climb back | off the path) {np.round(climb, 2)}  "
          f"P(left | on the path) {np.round(left, 2)}")

# %% [markdown]
# ## The slider: how shaky
#
# At 0 there is no covariate shift and BC is as good as anything (it only has to copy six
# actions). Move right: BC's curve drops with every extra slip it cannot recover from, while the
# IRL learners, which learn the recovery, lose less.

# %%
import ipywidgets as widgets

SHAKY = course.sized([0.0, 0.1, 0.2, 0.3, 0.4], [0.0, 0.2])


def shaky_config(shaky: float) -> ToyConfig:
    return base.with_(shaky=shaky)


course.precompute(SHAKY, lambda p: course.method_curves(shaky_config(p), METHODS, SEEDS))
shaky_panel = course.SliderPanel(
    widgets.SelectionSlider(options=SHAKY, value=0.2, description="shaky"),
    lambda p: course.comparison_drawing(shaky_config(p), METHODS, SEEDS,
                                        f"shaky hands {p:.1f}, b = 10"),
)
shaky_panel

# %%
for p in SHAKY:
    finals = {m: course.curves(shaky_config(p), m, SEEDS)[:, -1].mean() for m in METHODS}
    print(f"shaky {p:.1f}: " + "  ".join(f"{m} {v:.2f}" for m, v in finals.items()))
shaky_panel.slider.value = SHAKY[-1]
shaky_panel.slider.value = SHAKY[0]
print(f"slowest redraw: {max(shaky_panel.redraw_seconds):.3f} s")

# %% [markdown]
# ## Try this
#
# 1. Turn off the parent action (`parent_action=False`): nobody can recover now. Does BC still
#    lose to IRL, and why (or why not)?
# 2. BC's policy on the path is better than the IRL learners' early on. Plot the first 50
#    iterations: which method is ahead, and when does the order change?
# 3. Give BC a slower learning rate (`policy_lr=1e-3`). Is BC's plateau a matter of speed?
