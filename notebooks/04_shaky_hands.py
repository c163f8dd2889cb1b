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
# **Learning objectives.** After this notebook you can
# - describe the shaky-hands dynamics: random executed actions and the action that climbs back;
# - compare behaviour cloning (BC: copying the expert's action state by state) with MaxEntIRL,
#   ERB and ERB+EQB, and check the paper's claim against the measured plateaus;
# - read what each learner does off the expert's path, and what changes when reaching a leaf
#   ends the episode;
# - use the shaky slider to say when BC is enough.
#
# **Prerequisites.** Notebooks 1 to 3; supervised learning (a classifier fitted to labelled
# examples).

# %% [markdown]
# Isn't ERB just behaviour cloning (BC) with extra steps? Section 4.1 answers with a variant of
# the tree where the **learner** has shaky hands: with probability 0.2 its executed action is a
# uniformly random one instead of its choice, and one extra action climbs back to the parent, so
# a learner knocked off the path can recover. The expert's demonstrations stay clean.
#
# BC copies the expert's actions on the expert's states and knows nothing anywhere else, so once
# the shaky hands push it off the path it wanders. IRL learns from the learner's own rollouts
# too, in the real dynamics: its critic can find out that climbing back is worth something. The
# cell "What each learner does off the path" below measures both.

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
slips, steps, clean, episodes = 0, 0, 0, course.sized(2000, 200)
for _ in range(episodes):
    shaky_tree.reset()
    done, slipped = False, []
    while not done:
        _, _, terminated, truncated, info = shaky_tree.step(0)  # always choose leftmost
        slipped.append(info["executed_action"] != 0)
        done = terminated or truncated
    slips += sum(slipped)
    steps += len(slipped)
    clean += not any(slipped[: shaky_tree.depth])
slip = 0.2 * (1 - 1 / shaky_tree.n_actions)
print(f"slipped on {slips / steps:.3f} of {steps} steps (expected {slip:.3f})")
print(
    f"episodes with no slip in their first {shaky_tree.depth} steps: {clean / episodes:.2f} "
    f"(expected {(1 - slip) ** shaky_tree.depth:.2f})"
)

# %% [markdown]
# Even a learner that always *chooses* left reaches the bottom of the path only if none of its
# six steps down slips (the second line above: about 30% of the episodes), or if it climbs back
# after a slip. The true return with the parent action pays each level of the path once per
# episode (going up and down cannot farm reward), so the best return is still 6.
#
# ## Four learners under shaky hands
#
# Behaviour cloning, MaxEntIRL, ERB and ERB+EQB, 5 seeds each, with the paper's 20% shaky hands.
# With the parent action the return is a Monte-Carlo estimate (100 episodes per evaluation).
# $\eta_\pi = 10^{-2}$: this experiment is about **covariate shift**, not about a slow optimiser.
# Covariate shift is the gap between the states a policy was trained on and the states it meets
# when it runs: BC trains on the expert's states only, and every slip takes it to a state the
# expert never showed.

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
# The paper's Figure 1 (right) draws BC, MaxEntIRL, ERB and EQB under shaky hands, and its text
# (Section 4.1) says: "BC suffers from covariate shift, as it is unable to recover after
# stochastic perturbations have led it to off-expert-distribution states, while dynamics-aware
# ERB is able to recover to the expert path and converge to higher returns". Claim (d) of
# `python -m toytree claims` turns that into: BC plateaus below ERB and ERB+EQB, the plateau
# being the mean return over the last 10% of the iterations. The next cell checks it on the
# curves above and prints what it finds: this course reports what the package measures,
# whichever way it goes. It also runs the same check with a leaf that ends the episode, because
# the verdict depends on that choice (the section "The paper vs this toy" below explains why),
# and the cell after it asks whether the IRL learners do "recover to the expert path".

# %%
from toytree.claims import plateau as plateau_of

plateau = {m: plateau_of(course_curves.curves(base, m, SEEDS)) for m in METHODS}
for method, values in plateau.items():
    print(f"{method:10s} plateau {values.mean():.2f} +- {values.std():.2f}")
holds = all(plateau["bc"].mean() < plateau[m].mean() for m in ("erb", "erb+eqb"))
print("claim: BC plateaus below ERB and ERB+EQB ->", "HOLDS" if holds else "DOES NOT HOLD here")
leaf_plateau = {
    m: plateau_of(course_curves.curves(base.with_(absorbing_leaf=False), m, SEEDS)).mean()
    for m in ("bc", "erb", "erb+eqb")
}
holds_terminal = all(leaf_plateau["bc"] < leaf_plateau[m] for m in ("erb", "erb+eqb"))
print(
    f"the plateaus above use absorbing_leaf={base.absorbing_leaf}; with a leaf that ends the "
    f"episode instead: BC {leaf_plateau['bc']:.2f}, ERB {leaf_plateau['erb']:.2f}, ERB+EQB "
    f"{leaf_plateau['erb+eqb']:.2f} -> " + ("HOLDS" if holds_terminal else "DOES NOT HOLD")
)
if base.absorbing_leaf and holds != holds_terminal:
    print(
        "so the verdict depends on the leaf: here the claim "
        + ("holds only because the leaf is absorbing." if holds else "fails only with it.")
    )

# %% [markdown]
# ## What each learner does off the path, and at the end of it
#
# Two places tell the learners apart. **Off the path**, at a child of a path node where a slip
# lands the learner, the right move is to climb back (action $b$). BC never trained on such a
# state, so its policy there is still uniform, $1/(b+1) \approx 0.09$; the IRL learners visit
# such states in their own rollouts, as far down the path as their policies get. **At the last
# path node** the expert takes the last leftmost action, into a leaf. Here the leaf is
# *absorbing*, as in the MuJoCo setup of f-IRL (Ni et al., 2020, an inverse RL method that
# matches the learner's state distribution to the expert's, whose code the paper builds its
# MuJoCo runs on): the episode runs on to the time limit, the learner
# stays at the leaf, and the leaf's learned reward (high: the expert's demonstration sits there
# until the end) counts on every remaining step (`ToyConfig.absorbing_leaf`). The cell prints,
# for each learner, how often it takes the leftmost action along the path, and at the off-path
# children how many it has visited, how often it climbs back there, and at how many its critic
# values climbing back above every other action. BC has no critic (it fits its policy to the
# expert's actions and nothing else), so it has no values to print.

# %%
iterations = base.iterations
off_path = shaky_tree.first_node[1 : base.depth] + 1  # the second child of each path node
last = shaky_tree.first_node[base.depth - 1]  # the path node just above the leaves
up = base.branching  # the climb-back action, with the parent action only
if not base.parent_action:
    print("parent_action=False: no climb-back action exists, so only P(left | on the path) shows")
climbs, prefer_counts = {}, {}
for method in METHODS:
    snapshot = train(base, method, seed=0, snapshot_iterations=(iterations,)).snapshots[iterations]
    left = snapshot.policy(shaky_tree.first_node[: base.depth])[:, 0]
    print(f"{method:10s} P(left | on the path)        {np.round(left, 2)}")
    if not base.parent_action:
        continue
    climb = climbs[method] = snapshot.policy(off_path)[:, up]
    if method == "bc":
        print(f"{'':10s} P(climb back | off the path) {np.round(climb, 2)} (BC has no critic)")
        continue
    q_off = snapshot.values("q", off_path)
    visited = int(np.isin(off_path, snapshot.nodes).sum())
    prefers = prefer_counts[method] = int(
        (q_off[:, up] > np.delete(q_off, up, axis=1).max(axis=1)).sum()
    )
    q_left, q_up = snapshot.values("q", [last])[0, [0, up]]
    print(
        f"{'':10s} P(climb back | off the path) {np.round(climb, 2)}\n"
        f"{'':10s} of these {len(off_path)} off-path children: visited {visited}, its critic "
        f"values climbing back above every other action at {prefers}\n"
        f"{'':10s} at the last path node: Q(left) {q_left:.2f}, Q(climb back) {q_up:.2f}"
    )
if base.parent_action:
    irl_climb = np.concatenate([climbs["erb"], climbs["erb+eqb"]])
    print(
        f"\nERB's and ERB+EQB's policies climb back off the path with probability "
        f"{irl_climb.min():.2f} to {irl_climb.max():.2f} "
        f"(uniform: {1 / shaky_tree.n_actions:.2f}), while their critics value climbing back "
        f"above every other action at {prefer_counts['erb']} and {prefer_counts['erb+eqb']} of "
        f"the {len(off_path)} children."
    )

# %% [markdown]
# ### The paper vs this toy: what a terminal leaf does
#
# The paper does not say whether a leaf ends the episode under shaky hands. If it does
# (`absorbing_leaf=False`), the IRL learners stop short of the last reward: with the entropy
# weight $\alpha = 1$ every step that is not the last earns an entropy bonus, so under their own
# learned reward climbing back up at the last path node is worth more than finishing (the soft
# optimum). For ERB and ERB+EQB the hard optimum ($\alpha \to 0$) still goes down; MaxEntIRL's
# learned reward pays for going up and down, so even its hard optimum climbs back.
# `diagnostics/shaky_hands.py` measures this at 1000 iterations, and the cell prints those Q
# values from its committed output (`results/toytree/shaky_hands_diagnosis.txt`); then it
# compares the two conventions for ERB on this notebook's budget, with ERB's own critic at the
# last path node.

# %%
from toytree import reproduction

diagnosis = (course.repo_root() / "results" / "toytree" / "shaky_hands_diagnosis.txt").read_text()
print("terminal leaf, 1000 iterations, seed 0 (the committed diagnosis), at the last path node:")
for method, by_alpha in reproduction.parse_diagnosis_optima(diagnosis).items():
    print(
        f"  {method:9s} "
        + "; ".join(
            f"alpha {alpha:g}: Q(left) {q_left:.2f}, Q(climb back) {q_up:.2f} -> "
            + ("climbs back" if q_up > q_left else "goes down")
            for alpha, (q_left, q_up) in by_alpha.items()
        )
    )
terminal = base.with_(absorbing_leaf=False)
for name, config in (("absorbing leaf", base), ("terminal leaf", terminal)):
    snapshot = train(config, "erb", seed=0, snapshot_iterations=(iterations,)).snapshots[iterations]
    erb_plateau = plateau_of(course_curves.curves(config, "erb", SEEDS)).mean()
    bc_plateau = plateau_of(course_curves.curves(config, "bc", SEEDS)).mean()
    print(
        f"{name:15s} ERB: P(left | last path node) {snapshot.policy([last])[0, 0]:.2f}, "
        f"plateau {erb_plateau:.2f} (BC {bc_plateau:.2f})"
    )
    if config.parent_action:
        q_left, q_up = snapshot.values("q", [last])[0, [0, up]]
        print(
            f"{'':15s} its critic there: Q(left) {q_left:.2f}, Q(climb back) {q_up:.2f} -> "
            f"climbing back is worth more: {q_up > q_left}"
        )

# %% [markdown]
# ## The slider: how shaky
#
# At 0 there is no covariate shift: BC only has to copy six actions and does (the first line of
# the table after the slider). Move right and watch two things: how fast BC's curve drops with
# every slip it cannot recover from, and whether ERB and ERB+EQB lose less. If they do, do not
# put it down to a learned recovery alone: their critics value climbing back, but their
# policies climb back only a little more often than uniform (the last line of "What each
# learner does off the path"), and at shaky 0.2 with a leaf that ends the episode ERB ends
# below BC (the claim's cell). The table after the slider has the final returns at every
# position, and how much each method loses from the steadiest hands to the shakiest.

# %%
import ipywidgets as widgets

SHAKY = course.sized([0.0, 0.1, 0.2, 0.3, 0.4], [0.0, 0.2])


def shaky_config(shaky: float) -> ToyConfig:
    return base.with_(shaky=shaky)


course.precompute(SHAKY, lambda p: course_curves.method_curves(shaky_config(p), METHODS, SEEDS))
shaky_panel = course.SliderPanel(
    widgets.SelectionSlider(options=SHAKY, value=0.0, description="shaky"),
    lambda p: plots.comparison_drawing(
        shaky_config(p), METHODS, SEEDS, f"shaky hands {p:.1f}, b = 10"
    ),
)
shaky_panel

# %%
finals = {}
for p in SHAKY:
    finals[p] = {m: course_curves.curves(shaky_config(p), m, SEEDS)[:, -1].mean() for m in METHODS}
    print(f"shaky {p:.1f}: " + "  ".join(f"{m} {v:.2f}" for m, v in finals[p].items()))
loss = {m: finals[SHAKY[0]][m] - finals[SHAKY[-1]][m] for m in METHODS}
print(
    f"final return lost from shaky {SHAKY[0]:.1f} to {SHAKY[-1]:.1f}: "
    + "  ".join(f"{m} {v:.2f}" for m, v in loss.items())
    + f"\nERB and ERB+EQB lose less than BC: {loss['bc'] > max(loss['erb'], loss['erb+eqb'])}"
)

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
# Each item has a hint and a worked solution; open them after you have tried. The numbers in the
# solutions were measured with the package at the settings shown, and they are deterministic for
# the given seeds.
#
# 1. Turn off the parent action (`parent_action=False`): nobody can recover now. Does BC still
#    lose to IRL, and why (or why not)?
#
#    <details><summary>Hint</summary>
#
#    Change `base` only; the cell "What each learner does off the path" then says that there is
#    no climb-back action and shows only the policy on the path. Without a way back, what is the
#    best policy under shaky hands, and which learner copies it most directly?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, course_curves, train
#    from toytree.claims import plateau
#
#    base = ToyConfig(shaky=0.2, parent_action=False, policy_lr=1e-2, iterations=300,
#                     eval_episodes=100)
#    path = TreeMDP().first_node[:6]
#    for method in ["bc", "maxentirl", "erb", "erb+eqb"]:
#        values = plateau(course_curves.curves(base, method, 5))
#        snapshot = train(base, method, seed=0, snapshot_iterations=(300,)).snapshots[300]
#        print(f"{method:10s} plateau {values.mean():.2f} +- {values.std():.2f}, "
#              f"pi(left | path) {snapshot.policy(path)[:, 0].round(2)}")
#    print(f"always left under shaky hands: {sum(0.82**k for k in range(1, 7)):.2f}")
#    ```
#
#    No: BC wins now. Its plateau is 3.15 ± 0.00, ERB+EQB's 2.90 ± 0.00, ERB's 2.84 ± 0.01 and
#    MaxEntIRL's 1.31 ± 0.20. Without a way back, a slip can only be survived by not slipping,
#    so the best policy is to choose left at every path node, which earns
#    0.82 + 0.82² + ... + 0.82⁶ = 3.17 (each executed action is leftmost with probability
#    0.8 + 0.2/10 = 0.82). That is exactly the expert's policy, and BC copies it (it goes left
#    with probability 1.00 at every level after rounding, seed 0). The states off the path,
#    which BC knows nothing about, no longer matter: nothing there leads back to a reward. The
#    IRL learners' policies stay soft at the deep levels (ERB goes left with probability 0.82
#    and 0.65 at the last two), which costs them return.
#
#    </details>
#
# 2. BC's policy on the path is better than the IRL learners' early on. Plot the first 50
#    iterations: which method is ahead, and when does the order change?
#
#    <details><summary>Hint</summary>
#
#    The cached curves hold every iteration: slice them, `curves[:, :51]`, and hand the slices
#    to `plots.curves_drawing`. To find the crossing, compare the mean curves over the seeds.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from IPython.display import HTML, display
#
#    from toytree import ToyConfig, course, course_curves, expert_return, plots
#
#    METHODS = ["bc", "maxentirl", "erb", "erb+eqb"]
#    base = ToyConfig(shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300,
#                     eval_episodes=100)
#    first_50 = {m: course_curves.curves(base, m, 5)[:, :51] for m in METHODS}
#    fig, caption = plots.curves_drawing(first_50, expert_return(base), "the first 50 iterations")
#    display(course.show(fig), HTML(caption))
#    mean = {m: course_curves.curves(base, m, 5).mean(axis=0) for m in METHODS}
#    for m in ("erb", "erb+eqb"):
#        ahead = mean[m] > mean["bc"]
#        print(f"{m} ahead of bc from iteration {ahead.argmax()}, and behind it after that "
#              f"{(~ahead[ahead.argmax():]).sum()} times")
#    ```
#
#    BC leads from the first iteration: it reaches half of the expert's return at iteration
#    19 ± 3, ERB+EQB at 26 ± 1 and ERB at 38 ± 1 (the table under the figure, 5 seeds), and
#    MaxEntIRL stays near 0.14 over these 50 iterations (it climbs later: 0.29 at 100, 0.68 at
#    300). ERB+EQB's mean curve passes BC's at iteration 28 and
#    ERB's at iteration 43, and neither falls behind BC again up to iteration 300. BC has no
#    reward to learn: from its first batch it climbs log π(a_E | s_E) on the expert's states,
#    while the IRL learners' critics can prefer left only once the learned reward has grown
#    (by at most 0.01 per iteration).
#
#    </details>
#
# 3. Give BC a slower learning rate (`policy_lr=1e-3`). Is BC's plateau a matter of speed?
#
#    <details><summary>Hint</summary>
#
#    Try a faster rate too, and give the slow one more iterations. If speed were the issue, the
#    faster rate would end higher.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#    from toytree.claims import plateau
#
#    base = ToyConfig(shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300,
#                     eval_episodes=100)
#    for eta, iterations in [(1e-1, 300), (1e-2, 300), (1e-3, 300), (1e-3, 1000)]:
#        config = base.with_(policy_lr=eta, iterations=iterations)
#        values = plateau(course_curves.curves(config, "bc", 5))
#        print(f"bc, policy_lr {eta:.0e}, {iterations:4d} iterations: "
#              f"plateau {values.mean():.2f} +- {values.std():.2f}")
#    ```
#
#    No. BC's plateau is 3.44 ± 0.04 at `policy_lr=1e-1`, 3.41 ± 0.03 at `1e-2` and 3.08 ± 0.03
#    at `1e-3` after 300 iterations; with 1000 iterations the slow rate gets to 3.37 ± 0.02. A
#    slower rate only takes longer to reach the same ceiling, and a faster one does not raise
#    it: it stays below ERB (3.78 ± 0.07) and ERB+EQB (3.84 ± 0.07) at `1e-2`. The ceiling comes
#    from the states BC never trains on: off the path its policy stays uniform, so after a slip
#    it chooses to climb back with probability 1/11 only.
#
#    </details>
#
# 4. `ToyConfig(parent_return="final")` scores an episode by where it *ends* on the path instead
#    of the deepest level it reached. Which learners does that change, and why?
#
#    <details><summary>Hint</summary>
#
#    With the absorbing leaf an episode runs to the time limit. Where is a learner at the end of
#    it if it walked the path to the leaf, and where if it touched a path level and then kept
#    wandering (and climbing)?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#    from toytree.claims import plateau
#
#    base = ToyConfig(shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300,
#                     eval_episodes=100)
#    for method in ["bc", "maxentirl", "erb", "erb+eqb"]:
#        deepest = plateau(course_curves.curves(base, method, 5)).mean()
#        final = plateau(course_curves.curves(base.with_(parent_return="final"), method, 5)).mean()
#        print(f"{method:10s} plateau: deepest {deepest:.2f}, final {final:.2f}")
#    ```
#
#    Only MaxEntIRL changes: its plateau halves, from 0.68 to 0.34. BC (3.41 and 3.40), ERB
#    (3.78 and 3.77) and ERB+EQB (3.84 and 3.83) hardly move. A learner that walks down the path
#    reaches the leaf and stays there until the time limit (the leaf is absorbing), so where it
#    ends is as deep as it ever got. MaxEntIRL's policy is still close to uniform, and the
#    parent action is one of its 11 actions: its episodes reach a path level, then climb back
#    above it, and end shallower than their deepest point.
#
#    </details>
