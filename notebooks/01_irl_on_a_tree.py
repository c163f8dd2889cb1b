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
# # 1. Inverse RL on a tree
#
# The paper's toy problem (Section 6) is a tree. Every episode starts at the root and walks down
# one branch per step; the reward is given only for the **leftmost** action on the **leftmost**
# path. The expert always goes left. A learner that explores at random almost never finds that
# path, which is exactly what makes the inner RL loop of inverse RL slow.
#
# In this notebook: the tree as an environment, the expert's demonstration, the two loops of
# MaxEntIRL and the tabular learner, and a picture of the tree coloured by what the learner
# believes as it learns.
#
# The first cell reads `COURSE_SMOKE`: set it to `1` for a tiny, fast run (the tests do).

# %%
from toytree import course, plots

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## The tree MDP
#
# Nodes are integers in heap layout: the root is 0 and action $a$ at node $i$ leads to child
# $b\,i + 1 + a$. We start with a small tree, branching $b = 3$ and 4 decisions, so that it fits
# on the screen. `TreeMDP` has the Gymnasium interface: `reset` and `step`.

# %%
import numpy as np

from toytree import ToyConfig, TreeMDP, expert_return, soft_value_iteration, train

small = TreeMDP(branching=3, depth=4)
node, info = small.reset(seed=0)
rng = np.random.default_rng(0)
done = False
while not done:
    action = int(rng.integers(small.n_actions))
    node, reward, terminated, truncated, info = small.step(action)
    print(f"action {action} -> node {node:3d} (level {info['level']}), reward {reward}")
    done = terminated or truncated

# %% [markdown]
# A random walk earns a reward only while it stays on the leftmost path. The chance of taking the
# leftmost action $k$ times in a row is $b^{-k}$, so the expected return of the uniform policy is
# $\sum_{k=1}^{d} b^{-k}$: about 0.49 for this small tree and about 0.11 for the paper's tree
# ($b = 10$, 6 decisions), whose expert earns 6. Reaching the last reward of the paper's tree by
# chance takes a million episodes on average.

# %%
for b, depth in [(3, 4), (10, 6), (15, 6)]:
    uniform = sum(float(b) ** -k for k in range(1, depth + 1))
    print(f"b = {b:2d}, {depth} decisions: uniform policy earns {uniform:.3f}, the expert {depth}")

# %% [markdown]
# ## The expert's demonstration
#
# The demonstration is one clean walk down the leftmost path. Every transition carries the
# expert's **next** action $a'_E$ as well: EQB needs it (notebook 3). At the last transition the
# next node is a leaf, the episode is over ($d = 1$) and there is no next action (-1).

# %%
demo = small.expert_demo()
for row in zip(demo.node, demo.action, demo.next_node, demo.next_action, demo.done, strict=True):
    print("node {} action {} -> next node {} next expert action {} done {}".format(*row))

# %% [markdown]
# ## MaxEntIRL's two loops and the tabular learner
#
# The learner never sees the true reward. It keeps three tables: a reward $r(s, a)$, a critic
# $Q(s, a)$ and policy logits $v_\pi(s, \cdot)$, with $\pi = \mathrm{softmax}(v_\pi)$.
# One **iteration** (the x-axis of every curve in this course) has two parts.
#
# **Outer loop, the reward step** (Eq. 16): roll out the current policy, then raise the reward on
# the expert's pairs and lower it on the learner's pairs,
#
# $$
# r(s,a) := r(s,a) + \eta_r\,\mathbb{1}((s,a)\text{ is expert})
#   - \eta_r\,\mathbb{1}((s,a)\text{ is learner}).
# $$
#
# **Inner loop, $n$ SAC updates** on batches from the replay buffer, each a critic step (Eq. 11-12)
# and a policy step (Eq. 14-15), with $\gamma = \alpha = 1$:
#
# $$
# y = r + \gamma(1-d)\left(Q(s', \tilde a') - \log \pi(\tilde a' \mid s')\right),
#   \quad \tilde a' \sim \pi(\cdot \mid s'),
# $$
#
# $$
# Q(s,a) := Q(s,a) + \eta_Q\,(y - Q(s,a)),
# $$
#
# $$
# v_\pi := v_\pi + \eta_\pi \nabla_{v_\pi}
#   \mathbb{E}_{a \sim \pi(\cdot \mid s)}\left[Q(s,a) - \log \pi(a \mid s)\right].
# $$
#
# The policy is separate from the critic on purpose: in continuous control nobody can take a
# max over actions, so an actor has to chase the critic, and $\eta_\pi$ sets how fast it can.
# With `maxentirl` the batches hold only the learner's own transitions.

# %%
config = ToyConfig(branching=3, depth=4, iterations=course.sized(200, 60))
snapshot_iterations = sorted({int(i) for i in np.linspace(0, config.iterations, 11)})
result = train(config, "maxentirl", seed=0, snapshot_iterations=snapshot_iterations)
print(
    f"true return: {result.returns[0]:.3f} before learning, "
    f"{result.returns[-1]:.3f} after {config.iterations} iterations "
    f"(expert {expert_return(config):.0f})"
)

# %% [markdown]
# ## Watching it learn
#
# Each edge $(s, a)$ is coloured and thickened by the learner's $\pi(a \mid s)$; the expert's
# path is circled. Move the slider through the iterations and watch the path light up **from the
# root down**. The reward step raises $r$ on every expert pair alike, but the critic's value of
# going left at level $k$ adds up the learned rewards of all the path below it (Eq. 11), so the
# gap between left and the other actions is largest at the root and smallest at the last level,
# and the policy, which climbs that gap (Eq. 15), goes left at the top first.

# %%
import ipywidgets as widgets

tree_panel = course.SliderPanel(
    widgets.SelectionSlider(
        options=snapshot_iterations, value=snapshot_iterations[-1], description="iteration"
    ),
    lambda iteration: plots.learning_tree_drawing(small, result, iteration),
)
tree_panel

# %% [markdown]
# The same learner on the paper's tree ($b = 10$, 6 decisions) is too big to draw whole, so we
# draw its **spine**: row $k$ shows the $b$ actions at the path node of level $k$ (column 0 is
# the leftmost action). Colour by $Q(s, a)$ this time: the critic learns the value of the path,
# the policy follows.

# %%
paper_config = ToyConfig(iterations=course.sized(300, 20))
paper_tree = TreeMDP(branching=10, depth=6)
paper_result = train(
    paper_config, "maxentirl", seed=0, snapshot_iterations=(paper_config.iterations,)
)
fig, caption = plots.learning_tree_drawing(
    paper_tree, paper_result, paper_config.iterations, colour_by="q"
)
print(caption.replace("&pi;", "pi"))
course.show(fig)

# %% [markdown]
# Plain MaxEntIRL on the paper's tree is slow: after the whole run the deep levels are still
# nearly uniform, because the learner has to stumble on each leftmost action before its critic
# can value it. The next two notebooks are about the two recipes that fix this.
#
# ## A check: the critic against soft value iteration
#
# SAC's critic evaluates the soft values of the reward it is given. For the reward table the
# small learner ended with, soft value iteration (Section 3: $V(s) = \alpha \log \sum_a
# e^{Q(s,a)/\alpha}$) gives the exact soft-optimal $Q$. Along the expert's path, where the learner
# has the most data, its critic should be close to it.

# %%
final = result.snapshots[config.iterations]
reward_table = final.values("reward", np.arange(small.n_internal))
exact = soft_value_iteration(small, reward=reward_table)
path = small.first_node[: small.depth]
learned_q = final.values("q", path)[:, 0]
for level, (q_learned, q_exact) in enumerate(zip(learned_q, exact.q[path, 0], strict=True)):
    print(
        f"level {level}: learner Q(s, left) = {q_learned:6.3f}, soft value iteration {q_exact:6.3f}"
    )

# %% [markdown]
# ## Try this
#
# 1. Make the small tree bushier: `branching=5`. How many iterations until the path lights up?
# 2. Slow the policy down with `ToyConfig(..., policy_lr=1e-4)` and watch the gap between the
#    critic and the policy: the critic knows the path long before the policy takes it.
# 3. Train `"erb"` instead of `"maxentirl"` in the `train` call. Which levels change first now?
# 4. Compare `exact.policy[path, 0]` with `final.policy(path)[:, 0]`: which one is the learner
#    still missing, and why is the gap larger deeper in the tree?
