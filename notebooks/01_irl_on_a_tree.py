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
# **Learning objectives.** After this notebook you can
# - say what inverse RL learns from demonstrations, and name the two loops of maximum-entropy
#   inverse RL (MaxEntIRL);
# - step the tree MDP through its Gymnasium interface and read an expert's demonstration;
# - read the tabular learner's three updates (reward, critic, policy), and use the iteration
#   slider to say which level of the expert's path the learner gets right first, and why;
# - check the learner's values against the exact ones, computed by dynamic programming.
#
# **Prerequisites.** Python and NumPy; a Markov decision process, a policy, a return and a
# Q-value, as in any first course on reinforcement learning. No earlier notebook.

# %% [markdown]
# Inverse RL learns a reward from an expert's demonstrations, and a policy that is good under
# that reward. The inverse RL method this course starts from is **MaxEntIRL** (maximum-entropy
# inverse RL, Ziebart et al., 2008): it assumes the expert is soft-optimal (it maximises
# return plus the entropy of its choices) and alternates two loops. The outer loop takes one
# step on the reward, raising it where the expert goes and lowering it where the learner goes;
# the inner loop runs reinforcement learning on the current reward. In the paper that inner
# loop is **SAC** (Soft Actor-Critic, Haarnoja et al., 2018): a critic $Q(s, a)$ learned from a
# replay buffer of past transitions, and a separate policy (the actor) that climbs the critic,
# both with an entropy bonus weighted by $\alpha$. The toy's learner below does the same with
# tables.
#
# The paper's toy problem (Section 6) is a tree. Every episode starts at the root and walks down
# one branch per step; the reward is given only for the **leftmost** action on the **leftmost**
# path. The expert always goes left. A learner that explores at random walks the whole path once
# in $b^{d}$ episodes ($b$ actions at each node, $d$ decisions: a million on the paper's tree,
# $b = 10$ and $d = 6$; a cell below counts them). Whether that is what makes the inner RL loop
# of inverse RL slow here is a question this notebook measures at its end.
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
# chance takes $b^d$ episodes on average, the last number of each line below.

# %%
for b, depth in [(3, 4), (10, 6), (15, 6)]:
    uniform = sum(float(b) ** -k for k in range(1, depth + 1))
    print(
        f"b = {b:2d}, {depth} decisions: uniform policy earns {uniform:.3f}, the expert {depth}; "
        f"a random walk takes the whole path once in {b**depth:,d} episodes"
    )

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
# and the policy, which climbs that gap (Eq. 15), goes left at the top first. The cell after the
# slider prints both, level by level, and checks the two orders.

# %%
import ipywidgets as widgets
from IPython.display import HTML, display

tree_panel = course.SliderPanel(
    widgets.SelectionSlider(
        options=snapshot_iterations, value=snapshot_iterations[0], description="iteration"
    ),
    lambda iteration: plots.learning_tree_drawing(small, result, iteration),
)
tree_panel

# %%
small_path = small.first_node[: small.depth]
ordered, pi_left = {}, {}
for i in snapshot_iterations:
    snap = result.snapshots[i]
    q = snap.values("q", small_path)
    gap = q[:, 0] - q[:, 1:].max(axis=1)  # Q(left) minus the best other action's Q
    ordered[i] = bool(gap.max() > 0 and gap.argmax() == 0 and gap.argmin() == small.depth - 1)
    pi_left[i] = snap.policy(small_path)[:, 0]
    print(f"iteration {i:3d}: Q gap by level {np.round(gap, 2)}, pi(left) {pi_left[i].round(2)}")
since = next((i for i in ordered if all(ordered[j] for j in ordered if j >= i)), None)
print(
    "the Q gap is largest at the root and smallest at the last level "
    + (f"at every iteration shown from {since} on" if since is not None else "not at the end")
)
crossing = [next((i for i in pi_left if pi_left[i][k] > 0.5), None) for k in range(small.depth)]
top_first = crossing[0] is not None and all(c is None or c >= crossing[0] for c in crossing)
print(
    "first iteration shown with pi(left) > 1/2, level by level: "
    + ", ".join("never" if c is None else str(c) for c in crossing)
    + f" -> the root first: {top_first}"
)

# %% [markdown]
# The same learner on the paper's tree ($b = 10$, 6 decisions) is too big to draw whole, so we
# draw its **spine**: row $k$ shows the $b$ actions at the path node of level $k$ (column 0 is
# the leftmost action). Colour by $Q(s, a)$ this time: the critic learns the value of the path
# from the top, and the policy follows it. The cell under the figure compares the two level by
# level: the policy's $\pi(\text{left})$ and the softmax of the critic's $Q$, the policy the
# critic alone would pick.

# %%
paper_config = ToyConfig(iterations=course.sized(300, 20))
paper_tree = TreeMDP(branching=10, depth=6)
paper_result = train(
    paper_config, "maxentirl", seed=0, snapshot_iterations=(paper_config.iterations,)
)
fig, caption = plots.learning_tree_drawing(
    paper_tree, paper_result, paper_config.iterations, colour_by="q"
)
display(HTML(caption))
course.show(fig)

# %%
paper_snapshot = paper_result.snapshots[paper_config.iterations]
paper_path = paper_tree.first_node[: paper_tree.depth]
paper_pi_left = paper_snapshot.policy(paper_path)[:, 0]
paper_q = paper_snapshot.values("q", paper_path)
paper_q = np.exp(paper_q - paper_q.max(axis=1, keepdims=True))
critic_left = paper_q[:, 0] / paper_q.sum(axis=1)  # softmax of Q: the critic's own choice
uniform_left = 1 / paper_tree.branching
policy_moved = np.flatnonzero(paper_pi_left > uniform_left + 0.01)
critic_moved = np.flatnonzero(critic_left > uniform_left + 0.01)
print(
    f"after {paper_config.iterations} iterations: true return {paper_result.returns[-1]:.2f} of "
    f"{paper_tree.depth} ({paper_result.returns[-1] / paper_tree.depth:.0%} of the expert's); "
    f"pi(leftmost) at the root {paper_pi_left[0]:.2f}, at the last level {paper_pi_left[-1]:.2f} "
    f"(uniform: {uniform_left:.2f})"
)
print(f"pi(left) by level:           {np.round(paper_pi_left, 2)}")
print(f"softmax of Q(left) by level: {np.round(critic_left, 2)}")
print(
    f"moved left of uniform (by more than 0.01): the critic at levels {critic_moved.tolist()}, "
    f"the policy at levels {policy_moved.tolist()}; where the policy has moved, the critic is "
    f"further left: {bool(np.all(critic_left[policy_moved] > paper_pi_left[policy_moved]))}"
)

# %% [markdown]
# Plain MaxEntIRL on the paper's tree is slow: after the whole run its return is the share of the
# expert's printed above (well under half of it at full size), and its policy has moved from
# uniform only at the top of the path. The next two notebooks are about the two recipes that
# speed it up.
#
# ## An off-the-shelf agent with the true reward
#
# Is finding the path the hard part? Stable-Baselines3's DQN, with its default settings, learns
# the paper's tree from the **true** reward, with no expert, for as many environment steps as
# the MaxEntIRL learner above took (10 rollouts of 6 steps per iteration). It sees a node as the
# actions that lead to it from the root (`gymnasium.make("toytree/Tree-v0", branching=10,
# depth=6, observation="path")`: a million nodes are too many to one-hot encode).

# %%
from toytree.off_the_shelf import dqn_true_reward_curve, learner_env_steps

budget = learner_env_steps(paper_config)
dqn = dqn_true_reward_curve(paper_config, steps=budget, seed=0, evaluations=course.sized(6, 2))
for steps, dqn_return in zip(dqn.steps, dqn.returns, strict=True):
    print(f"DQN, true reward, after {steps:6d} steps: greedy return {dqn_return:.0f}")
solved = dqn.steps[dqn.returns >= paper_tree.depth]
print(
    f"MaxEntIRL after the same {budget} steps: true return {paper_result.returns[-1]:.2f}; DQN "
    + (f"walks the whole path from step {solved[0]} on" if len(solved) else "never walks it")
)

# %% [markdown]
# On this tree the true reward pays every correct step, so an agent can learn the path one level
# at a time: once the levels above are right, the next one is a 1-in-10 guess. The lines above
# say whether DQN got there within the budget (with `COURSE_SMOKE` the budget is much shorter).
# At full size it does, and then exploring the tree is not, by itself, what makes the toy's inner
# loop slow. The toy's learner takes small, soft steps of its policy ($\eta_\pi$)
# towards a critic of a reward that is itself still being learned; notebook 3 shows how much that
# step size decides, and EQB is the recipe aimed at it.
#
# ## A check: the critic against soft value iteration
#
# SAC's critic evaluates the soft values of the reward it is given. For the reward table the
# small learner ended with, soft value iteration (Section 3: $V(s) = \alpha \log \sum_a
# e^{Q(s,a)/\alpha}$) gives the exact soft-optimal $Q$. Along the expert's path, where the learner
# has the most data, its critic should be close to it; the last line gives the largest
# difference.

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
gaps = np.abs(learned_q - exact.q[path, 0])
print(f"largest difference along the path: {gaps.max():.3f} (level {gaps.argmax()})")

# %% [markdown]
# ## Try this
#
# Each item has a hint and a worked solution; open them after you have tried. The numbers in the
# solutions were measured with the package at the settings shown, and they are deterministic for
# the given seeds.
#
# 1. Make the small tree bushier: `branching=5`. How many iterations until the path lights up?
#
#    <details><summary>Hint</summary>
#
#    Change both the tree (`TreeMDP(branching=5, depth=4)`) and the learner
#    (`ToyConfig(branching=5, depth=4, ...)`), and give it more than 200 iterations. "Lights up"
#    needs a number: take the first iteration at which the true return reaches half (2 of 4), or
#    90%, of the expert's return.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, learning_curves
#    from toytree.levels import first_at_or_above
#
#    for b in (3, 5):
#        config = ToyConfig(branching=b, depth=4, iterations=600)
#        curves = learning_curves(config, "maxentirl", range(5))
#        print(f"b = {b}: 50% of the expert at", first_at_or_above(curves, 0.5 * 4))
#        print(f"b = {b}: 90% of the expert at", first_at_or_above(curves, 0.9 * 4))
#    ```
#
#    Over seeds 0-4, half of the expert's return comes at iterations 153-157 with b = 3 and at
#    251-265 with b = 5; 90% comes at 432-447 and 448-461. So at 200 iterations (the notebook's
#    budget) the b = 5 tree is only partly lit. The first half is slower because a learner with
#    five actions per node takes the leftmost one by chance less often (1/5 instead of 1/3), so
#    its critic sees the path later. The last stretch takes about as long for both trees: it is
#    set by how fast the learned reward can grow (at most 0.01 per iteration, the reward
#    learning rate), and that does not depend on b.
#
#    </details>
#
# 2. Slow the policy down with `ToyConfig(..., policy_lr=1e-4)` and watch the gap between the
#    critic and the policy: the critic knows the path long before the policy takes it.
#
#    <details><summary>Hint</summary>
#
#    "What the critic knows" is the policy the critic alone would pick, the softmax of its Q
#    values (the soft-greedy policy at α = 1). Compare it with the learner's own policy,
#    `final.policy(path)[:, 0]`, along the path at the end of the run, for both learning rates.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    import numpy as np
#
#    from toytree import ToyConfig, TreeMDP, train
#
#    small = TreeMDP(branching=3, depth=4)
#    path = small.first_node[: small.depth]
#    for eta in (1e-3, 1e-4):
#        config = ToyConfig(branching=3, depth=4, iterations=200, policy_lr=eta)
#        result = train(config, "maxentirl", seed=0, snapshot_iterations=(200,))
#        final = result.snapshots[200]
#        q = final.values("q", path)
#        print(f"eta_pi {eta:.0e}: return {result.returns[-1]:.2f}")
#        print("  policy   pi(left):", final.policy(path)[:, 0].round(2))
#        print("  critic softmax(Q):", (np.exp(q[:, 0]) / np.exp(q).sum(axis=1)).round(2))
#    ```
#
#    After 200 iterations (seed 0) the critic's soft-greedy policy is nearly the same at both
#    rates: it goes left with probability 0.91, 0.91, 0.87, 0.76 at the four path levels with
#    `policy_lr=1e-3` and 0.89, 0.90, 0.86, 0.76 with `1e-4`. The policy is not: 0.88, 0.86,
#    0.79, 0.62 at `1e-3` but only 0.69, 0.53, 0.40, 0.35 at `1e-4`, and the true return drops
#    from 2.61 to 1.26. The critic learns from the reward at the same pace whatever the policy
#    does; the policy climbs the critic in steps proportional to its learning rate.
#
#    </details>
#
# 3. Train `"erb"` instead of `"maxentirl"` in the `train` call. Which levels change first now?
#
#    <details><summary>Hint</summary>
#
#    Look at the first snapshots (the slider's first positions, or
#    `result.snapshots[i].policy(path)[:, 0]` for small `i`). For the last level, remember that
#    its next node is a leaf: what is its critic target made of?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, train
#
#    path = TreeMDP(branching=3, depth=4).first_node[:4]
#    config = ToyConfig(branching=3, depth=4, iterations=200)
#    for method in ("maxentirl", "erb"):
#        result = train(config, method, seed=0, snapshot_iterations=(5, 20, 40))
#        for i in (5, 20, 40):
#            print(method, i, result.snapshots[i].policy(path)[:, 0].round(2))
#    ```
#
#    With ERB the top three levels move together from the very first iterations instead of
#    one after the other from the root: after 5 iterations their probability of going left is
#    0.39, 0.39, 0.38 (MaxEntIRL: 0.30, 0.33, 0.33; uniform is 0.33), after 20 it is 0.49, 0.44,
#    0.46 (MaxEntIRL: 0.34, 0.32, 0.34). The last level lags (0.33, 0.35, 0.38 after 5, 20, 40
#    iterations): its next node is a leaf, so its target is the learned reward alone, which
#    grows by at most 0.01 per iteration, while at the upper levels the critic adds the value of
#    the next path node, which it learns from the expert rows of every batch.
#
#    </details>
#
# 4. Compare `exact.policy[path, 0]` with `final.policy(path)[:, 0]`: which one is the learner
#    still missing, and why is the gap larger deeper in the tree?
#
#    <details><summary>Hint</summary>
#
#    Add a third line: the softmax of the learner's own Q along the path. Then ask at which states
#    the policy step (Eq. 15) runs: MaxEntIRL's batches hold only the learner's own transitions.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    import numpy as np
#
#    from toytree import ToyConfig, TreeMDP, soft_value_iteration, train
#
#    small = TreeMDP(branching=3, depth=4)
#    path = small.first_node[: small.depth]
#    result = train(ToyConfig(branching=3, depth=4, iterations=200), "maxentirl", seed=0,
#                   snapshot_iterations=(200,))
#    final = result.snapshots[200]
#    reward_table = final.values("reward", np.arange(small.n_internal))
#    exact = soft_value_iteration(small, reward=reward_table)
#    q = final.values("q", path)
#    print("soft value iteration:", exact.policy[path, 0].round(2))
#    print("learner's policy:    ", final.policy(path)[:, 0].round(2))
#    print("learner's softmax(Q):", (np.exp(q[:, 0]) / np.exp(q).sum(axis=1)).round(2))
#    ```
#
#    Soft value iteration goes left with probability 0.91, 0.91, 0.88, 0.77 along the path, the
#    learner's policy with 0.88, 0.86, 0.79, 0.62, and the softmax of the learner's own critic
#    with 0.91, 0.91, 0.87, 0.76. The critic has (almost) the exact soft-optimal answer; what the
#    learner is missing is the policy, which lags behind its critic. The lag grows with depth
#    because the policy only steps at the states of its batches, and MaxEntIRL's batches hold the
#    learner's own transitions: the path node of level k is in them only when the learner went
#    left at every level above it. The deep levels also got their large Q gaps last (the path
#    lights up from the root down).
#
#    </details>
