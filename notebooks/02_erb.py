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
# **Learning objectives.** After this notebook you can
# - say what a batch of expert replay bootstrapping (ERB) holds: a fraction $f$ of expert
#   transitions beside the learner's own;
# - compare ERB with plain MaxEntIRL on the paper's tree, in return per iteration;
# - use the expert-fraction slider to say what ERB is at $f = 0$ and what a table of values
#   cannot show at $f = 1$.
#
# **Prerequisites.** Notebook 1 (the tree, MaxEntIRL's two loops, the critic and policy steps);
# what a replay buffer is.

# %% [markdown]
# In notebook 1 plain MaxEntIRL crawled (the table below shows it again: in this notebook's
# budget it does not reach half of the expert's return): its critic can only value a leftmost
# action after the policy has *taken* it, and on the paper's tree ($b = 10$) a uniform learner
# takes the first five leftmost actions once in $10^5$ episodes. Yet the demonstration shows
# those transitions plainly.
# **Expert replay bootstrapping** (ERB, Section 4, Algorithm 1) puts them in the learner's
# batches: every SAC batch $B$ is a batch $B_E$ of expert transitions, a fixed fraction $f$ of
# it, joined to a batch $B_L$ of the learner's own transitions, with the total size unchanged,
#
# $$
# B = B_E \cup B_L, \qquad |B_E| = f\,|B|, \quad |B_L| = (1 - f)\,|B| .
# $$
#
# (The paper's Algorithm 1 writes this step as an update of its policy batch,
# "$B_P = B_E \cup B_P$": the $B_P$ on the right is the batch drawn from the learner's replay
# buffer, the one on the left the batch SAC trains on. All its runs use $f = 1/2$, Section 7.)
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
# of the path in parallel, the last level slowest (its next node is a leaf, so its target is the
# learned reward alone). MaxEntIRL has to wait for the policy to stumble onto each level. The
# cell below looks inside seed 0 early in the run: the critic's gap between left and the best
# other action, and the policy's $\pi(\text{left})$, at each level of the path.

# %%
from toytree import TreeMDP, train

path = TreeMDP(branching=base.branching, depth=base.depth).first_node[: base.depth]
early = (base.iterations // 30, base.iterations // 6)
uniform = 1 / base.branching
for method in ("maxentirl", "erb"):
    snapshots = train(base, method, seed=0, snapshot_iterations=early).snapshots
    for i in early:
        q = snapshots[i].values("q", path)
        gap = q[:, 0] - q[:, 1:].max(axis=1)
        left = snapshots[i].policy(path)[:, 0]
        print(
            f"{method:9s} iteration {i:2d}: Q gap {np.round(gap, 2)}, pi(left) {left.round(2)}\n"
            f"{'':9s} the critic prefers left at {int((gap > 0).sum())} of {len(path)} levels, "
            f"the policy has moved left of uniform (by more than 0.05) at levels "
            f"{np.flatnonzero(left > uniform + 0.05).tolist()}"
        )

# %% [markdown]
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
from toytree.levels import first_at_or_above

final_of, half_of = {}, {}
for f in FRACTIONS:
    runs = course_curves.curves(fraction_config(f), "erb", SEEDS)
    final_of[f] = runs[:, -1].mean()
    half = first_at_or_above(runs, 0.5 * expert_return(base))
    half_of[f] = np.inf if np.isnan(half).any() else half.mean()
    print(
        f"expert fraction {f:4.2f}: final return {final_of[f]:.2f} +- {runs[:, -1].std():.2f}, "
        "half of the expert's return at iteration "
        + (f"{half_of[f]:.0f}" if np.isfinite(half_of[f]) else f"> {base.iterations}")
        + " (mean over seeds)"
    )
fastest = min(FRACTIONS, key=lambda f: (half_of[f], -final_of[f]))
highest = max(FRACTIONS, key=final_of.get)
print(f"fastest to half of the expert: fraction {fastest}; highest final return: {highest}")

# %% [markdown]
# **Look at fraction 1.** In this tabular toy, a batch of expert transitions only is not worse:
# it is the fastest and ends highest (the last line above). The paper explains its MuJoCo
# result with the missing "normalizing force": without learner samples nothing lowers the
# critic's values on non-expert states, and with a neural network those values float up with
# the expert's. A *table* does not generalise: a state the batch never holds keeps its initial
# value, so the toy cannot show that failure. What the learner transitions still bring here
# shows up once the learner leaves the path, which the shaky hands of notebook 4 make it do (the
# first item of Try this below measures it).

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
# Each item has a hint and a worked solution; open them after you have tried. The numbers in the
# solutions were measured with the package at the settings shown, and they are deterministic for
# the given seeds.
#
# 1. Rerun the notebook with `base = ToyConfig(shaky=0.2, parent_action=True, ...)` (the
#    learner slips off the path and can climb back) and move the slider again: is fraction 1
#    still the fastest once the learner's own states matter?
#
#    <details><summary>Hint</summary>
#
#    "Fastest" has two readings: how soon a fraction gets going (the iterations to half of the
#    expert's return) and where it ends. With the parent action the return is a Monte-Carlo
#    estimate, so compare the plateaus (the mean over the last 10% of the iterations,
#    `toytree.claims.plateau`) rather than the single last point.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#    from toytree.claims import plateau
#    from toytree.levels import first_at_or_above
#
#    base = ToyConfig(shaky=0.2, parent_action=True, iterations=300)
#    for f in [0.0, 0.1, 0.25, 0.5, 0.75, 1.0]:
#        curves = course_curves.curves(base.with_(expert_fraction=f), "erb", 5)
#        print(f"fraction {f:4.2f}: 50% of the expert at", first_at_or_above(curves, 3.0),
#              f"plateau {plateau(curves).mean():.2f} +- {plateau(curves).std():.2f}")
#    ```
#
#    Fraction 1 still gets going first: it reaches half of the expert's return at iterations
#    62-65 (seeds 0-4), fraction 0.5 at 93-96, 0.25 at 136-138, 0.1 at 227-233; fraction 0
#    (MaxEntIRL) never does. But it no longer ends best: the plateau is 3.44 ± 0.04 at fraction
#    1, 3.45 ± 0.03 at 0.75, 3.48 ± 0.03 at 0.5 and 3.65 ± 0.02 at 0.25. At fraction 1 no batch
#    holds a learner row, so, like behaviour cloning in notebook 4, the learner never trains on
#    the states a slip lands on, where it has to learn that climbing back is worth something.
#
#    </details>
#
# 2. Change `base` to `policy_lr=1e-4`. ERB's head start shrinks: why does a slow policy hurt
#    ERB even though the critic already sees the expert's transitions? (Notebook 3 answers.)
#
#    <details><summary>Hint</summary>
#
#    Look at two things at the root after the run: the critic's gap between the leftmost action
#    and the best other one, and the policy's probability of going left. Then look at Eq. 11:
#    which action does the target use at the next state?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, course_curves, train
#
#    root = TreeMDP().first_node[0]
#    for eta in (1e-3, 1e-4):
#        base = ToyConfig(iterations=300, policy_lr=eta)
#        for method in ("maxentirl", "erb", "erb+eqb"):
#            final = course_curves.curves(base, method, 5)[:, -1].mean()
#            snapshot = train(base, method, seed=0, snapshot_iterations=(300,)).snapshots[300]
#            q = snapshot.values("q", [root])[0]
#            print(f"eta_pi {eta:.0e} {method:9s}: final return {final:.2f}, "
#                  f"root: Q(left) - max Q(other) {q[0] - q[1:].max():.2f}, "
#                  f"pi(left) {snapshot.policy([root])[0, 0]:.2f}")
#    ```
#
#    ERB's final return falls from 4.63 at `policy_lr=1e-3` to 0.42 at `1e-4` (MaxEntIRL: 1.16
#    and 0.24; the uniform policy earns 0.11). Two things slow it down. The policy itself: each
#    step moves its logits by the learning rate times the gradient, so it follows the same
#    critic ten times slower (at the root it goes left with probability 0.30 instead of 0.96,
#    seed 0). And the critic: its target on an expert transition values the next state with the
#    *policy's* next action (Eq. 11), drawn from a policy that is still nearly uniform, so the
#    value of the path below does not add up towards the root (its gap at the root is 4.19
#    instead of 6.25). ERB+EQB at `1e-4` uses the expert's next action there instead: a root gap
#    of 12.40, a policy going left with probability 0.87 and a final return of 2.12.
#
#    </details>
#
# 3. `ToyConfig.policy_on_expert_states=False` updates the policy on the learner rows of the
#    batch only. Which part of ERB's gain comes from the critic and which from the actor?
#
#    <details><summary>Hint</summary>
#
#    Train ERB with and without the option and compare three things: the final return, the
#    critic's gap Q(left) − max Q(other) along the path, and the policy along the path.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, course_curves, train
#
#    path = TreeMDP().first_node[:6]
#    base = ToyConfig(iterations=300)
#    for name, config, method in [
#        ("maxentirl", base, "maxentirl"),
#        ("erb", base, "erb"),
#        ("erb, actor on learner rows", base.with_(policy_on_expert_states=False), "erb"),
#        ("erb+eqb, actor on learner rows", base.with_(policy_on_expert_states=False), "erb+eqb"),
#    ]:
#        finals = course_curves.curves(config, method, 5)[:, -1]
#        snapshot = train(config, method, seed=0, snapshot_iterations=(300,)).snapshots[300]
#        q = snapshot.values("q", path)
#        print(f"{name:31s} final {finals.mean():.2f} +- {finals.std():.2f}")
#        print("   Q(left) - max Q(other):", (q[:, 0] - q[:, 1:].max(axis=1)).round(2))
#        print("   pi(left):              ", snapshot.policy(path)[:, 0].round(2))
#    ```
#
#    With the actor on learner rows only, ERB ends at 1.16 ± 0.04, where MaxEntIRL ends
#    (1.16 ± 0.17), against 4.63 ± 0.02 for full ERB. The critic part of ERB still works: its
#    gap is positive at every level of the path (3.97, 3.78, 4.49, 5.31, 5.54, 2.99, seed 0),
#    where MaxEntIRL's is negative or zero below level 2. But the policy only moved where the
#    learner goes by itself (left with probability 0.77 and 0.43 at levels 0 and 1, the uniform
#    0.10 from level 3 on). At this learning rate, ERB's gain in return comes from the actor's
#    steps on the expert's states; the critic's knowledge of the path is useless to a policy
#    that never steps where the path is. EQB's stronger critic gets part of it back (2.64 ±
#    0.02 with the actor on learner rows only).
#
#    </details>
