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
# **Learning objectives.** After this notebook you can
# - count how rare the expert's path is for a random learner as the branching factor $b$ grows;
# - use the branching slider to compare MaxEntIRL, ERB and ERB+EQB from $b = 2$ to $b = 15$;
# - read the recipes' gain over MaxEntIRL by branching factor, and say which part of an ERB
#   batch does not depend on $b$.
#
# **Prerequisites.** Notebooks 1 to 3 (the tree, ERB, EQB).

# %% [markdown]
# The paper runs its toy with branching factor $b = 10$ and $b = 15$ (Section 6, Figure 2,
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
# the tree's size (in heap layout, internal nodes $\sum_{k<d} b^k = (b^d - 1)/(b - 1)$) grows
# almost as fast. The learner's tables only grow with the states it actually visits: the last
# column counts the states a MaxEntIRL learner's tables hold after this notebook's run (seed 0).

# %%
from toytree import ToyConfig, TreeMDP, train

RUN = course.sized(300, 30)
for b in (2, 3, 5, 10, 15):
    tree = TreeMDP(branching=b, depth=6)
    run = train(
        ToyConfig(branching=b, iterations=RUN), "maxentirl", seed=0, snapshot_iterations=(RUN,)
    )
    held = len(run.snapshots[RUN].nodes)
    print(
        f"b = {b:2d}: {tree.n_internal:>9,d} inner nodes, "
        f"a random walk completes the path once in {b**6:>10,d} episodes; "
        f"the tables hold {held:,d} states ({held / tree.n_internal:.0%} of the inner nodes)"
    )

# %% [markdown]
# ## The slider: branching factor
#
# MaxEntIRL, ERB and ERB+EQB at $\eta_\pi = 10^{-3}$, 5 seeds each. Move the slider from $b = 2$
# (almost no exploration problem) to $b = 15$ (the paper's hard case). Watch MaxEntIRL fall off
# first and furthest: it has to find every leftmost action itself. The cell after the next
# heading measures it: how much final return each method loses from one branching factor to the
# next.

# %%
import ipywidgets as widgets
import numpy as np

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
# which also rewards getting there sooner), each judged by whether it grows with $b$; then the
# iteration at which each method's mean curve first reaches half of the expert's return, and
# where ERB+EQB is behind ERB.

# %%
from toytree.levels import first_at_or_above

gains, finals, areas, halfway = {}, {}, {}, {}
for b in BRANCHINGS:
    runs = {m: course_curves.curves(branching_config(b), m, SEEDS) for m in METHODS}
    finals[b] = final = {m: c[:, -1].mean() for m, c in runs.items()}
    areas[b] = area = {m: c.mean() for m, c in runs.items()}
    halfway[b] = {
        m: first_at_or_above(c.mean(0, keepdims=True), 0.5 * base.depth)[0] for m, c in runs.items()
    }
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
    by_b = [areas[b][method] - areas[b]["maxentirl"] for b in BRANCHINGS]
    grows = bool(np.all(np.diff(by_b) >= 0))
    print(
        f"{method}: gain in mean over iterations over maxentirl by b "
        + ", ".join(f"{g:+.2f}" for g in by_b)
        + (" -> grows with b" if grows else " -> does not grow steadily with b")
    )
for b in BRANCHINGS:
    print(
        f"b = {b:2d}: mean curve first at half of the expert's return at iteration "
        + "  ".join(f"{m} {'never' if np.isnan(h) else f'{h:.0f}'}" for m, h in halfway[b].items())
    )
eqb_behind = [b for b in BRANCHINGS if areas[b]["erb+eqb"] < areas[b]["erb"]]
print(
    "ERB+EQB below ERB in mean over iterations at b = "
    + (", ".join(str(b) for b in eqb_behind) or "none")
    + "".join(
        f"; at b = {b}: {areas[b]['erb+eqb']:.2f} against {areas[b]['erb']:.2f}" for b in eqb_behind
    )
)
steps = list(zip(BRANCHINGS, BRANCHINGS[1:], strict=False))
drops = {m: [finals[a][m] - finals[c][m] for a, c in steps] for m in METHODS}
for method, values in drops.items():
    print(
        f"{method}: final return lost from each b to the next "
        + ", ".join(f"{a}->{c} {v:+.2f}" for (a, c), v in zip(steps, values, strict=True))
        + f"; in all {sum(values):+.2f}"
    )
most = [max(METHODS, key=lambda m, k=k: drops[m][k]) for k in range(len(steps))]
print(
    "the method that loses most at each step: "
    + ", ".join(most)
    + f"; MaxEntIRL loses most at every step: {all(m == 'maxentirl' for m in most)}"
)

# %% [markdown]
# At this $\eta_\pi = 10^{-3}$ EQB is no help at the larger branching factors: where the last
# line above puts ERB+EQB below ERB in mean over iterations, its curve is the slower one (the
# lines before it give the iterations to half of the expert's return). Notebook 3 measured
# where EQB helps: most when the policy is slow, and $10^{-3}$ is not the slow end. Both recipes
# still end above MaxEntIRL from $b = 3$ on, by more as $b$ grows; their gain in mean over
# iterations grows up to $b = 10$ and then stops (the "gain in mean over iterations" lines).
#
# The claims report checks the same claim on the toy's full grid (1000 iterations, 5 seeds, three
# policy learning rates), averaged over the learning rates; the box quotes its committed output
# with the rate-by-rate gains.

# %%
from toytree.reproduction import parse_claims

claims = parse_claims((course.repo_root() / "results" / "toytree" / "claims.txt").read_text())
claim_c = next(c for c in claims.claims if c.key == "c")
course.paper_vs_toy(
    f"{claim_c.statement} (checked as: {claim_c.rule}).",
    [*claim_c.measured, "verdict: " + ("PASS" if claim_c.passed else "FAIL")],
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
# Each item has a hint and a worked solution; open them after you have tried. The numbers in the
# solutions were measured with the package at the settings shown, and they are deterministic for
# the given seeds.
#
# 1. Combine this notebook with notebook 3: at $b = 15$, set `policy_lr=1e-4`. Is EQB's
#    advantage over ERB bigger or smaller than at $b = 10$?
#
#    <details><summary>Hint</summary>
#
#    Change `base` to `ToyConfig(policy_lr=1e-4, iterations=...)`; the slider and the gains cell
#    then use it at every branching factor. Compare ERB+EQB − ERB at b = 10 and b = 15, and
#    also look at how much both earn.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#
#    METHODS = ["maxentirl", "erb", "erb+eqb"]
#    base = ToyConfig(policy_lr=1e-4, iterations=300)
#    for b in (10, 15):
#        runs = course_curves.method_curves(base.with_(branching=b), METHODS, 5)
#        final = {m: c[:, -1].mean() for m, c in runs.items()}
#        print(f"b = {b}: " + "  ".join(f"{m} {v:.2f}" for m, v in final.items())
#              + f"  erb+eqb - erb {final['erb+eqb'] - final['erb']:+.2f}")
#    ```
#
#    In final return after 300 iterations it is smaller at b = 15: +1.08 (MaxEntIRL 0.12, ERB
#    0.17, ERB+EQB 1.25) against +1.71 at b = 10 (0.24, 0.42, 2.12). Both bootstrapped learners
#    earn less on the wider tree, and ERB has barely left the uniform policy's return (0.07 at
#    b = 15), so relative to ERB the lead is larger: 7.4 times ERB's return against 5.1 times.
#    Notebook 3's first item has the same runs and the longer committed study, which by area
#    under the curve over 1000 iterations finds the lead larger at b = 15.
#
#    </details>
#
# 2. Make the tree deeper instead of wider (`depth=8`). Which hurts MaxEntIRL more: one more
#    level, or a larger $b$?
#
#    <details><summary>Hint</summary>
#
#    The expert's return is the depth, so compare shares of it. A random walk completes the
#    path once in b to the power depth episodes: 15⁶ is about 10⁷, the same as one more level
#    at b = 10. Look at seed 0's policy along the path too.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, course_curves, train
#
#    for b, depth in [(10, 6), (10, 7), (10, 8), (15, 6)]:
#        config = ToyConfig(branching=b, depth=depth, iterations=300)
#        for method in ("maxentirl", "erb"):
#            final = course_curves.curves(config, method, 5)[:, -1].mean()
#            share = final / depth
#            print(f"b = {b}, depth {depth}: {method:9s} {final:.2f} of {depth} ({share:.0%})")
#        path = TreeMDP(branching=b, depth=depth).first_node[:depth]
#        snapshot = train(config, "maxentirl", seed=0, snapshot_iterations=(300,)).snapshots[300]
#        print("   maxentirl pi(left | path):", snapshot.policy(path)[:, 0].round(2))
#    ```
#
#    After 300 iterations MaxEntIRL earns 19% of the expert's return at b = 10 and depth 6, 14%
#    with one more level, 10% with two more, and 12% at b = 15. So the larger b hurts more than
#    one more level, although the random-walk odds are about the same, and about as much as two
#    more levels (which make those odds 10 times worse). The policies say why: MaxEntIRL only
#    learns the top of the path in this budget. A deeper tree slows those top levels a little
#    (left at the root with probability 0.75, 0.71 and 0.69 at depth 6, 7 and 8) and adds levels
#    it never reaches anyway (0.10, uniform, below level 2); a wider tree makes the top levels
#    themselves harder to find (0.60 at the root and 0.13 at level 1 for b = 15, against 0.75
#    and 0.39). ERB does not mind either: 77%, 81%, 84% and 77%.
#
#    </details>
#
# 3. ERB's final return changes little between $b = 5$ and $b = 15$ while MaxEntIRL's
#    collapses. Find the reason in the ERB batch: which part of it does not get harder to fill
#    when $b$ grows?
#
#    <details><summary>Hint</summary>
#
#    `recipes.erb_split(100, 0.5)` says how a batch is split, and `TreeMDP(b, 6).expert_demo()`
#    what the expert half is drawn from. Does either depend on b?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, TreeMDP, course_curves, recipes
#
#    print("expert and learner rows of a batch of 100:", recipes.erb_split(100, 0.5))
#    for b in (5, 10, 15):
#        demo = TreeMDP(branching=b, depth=6).expert_demo()
#        config = ToyConfig(branching=b, iterations=300)
#        erb = course_curves.curves(config, "erb", 5)[:, -1].mean()
#        maxent = course_curves.curves(config, "maxentirl", 5)[:, -1].mean()
#        print(f"b = {b:2d}: demonstration nodes {demo.node}, "
#              f"erb {erb:.2f}, maxentirl {maxent:.2f}")
#    ```
#
#    The expert half. Every ERB batch holds 50 expert rows and 50 learner rows, and the expert
#    rows are drawn from the same six transitions down the path whatever b is (only the node
#    numbers change: 0, 1, 6, 31, 156, 781 at b = 5; 0, 1, 16, 241, 3616, 54241 at b = 15). So
#    the critic and the actor see the whole path in practically every batch, at every b. Only
#    the learner half depends on exploration, and that is all MaxEntIRL has: its final return
#    falls from 2.60 at b = 5 to 1.16 at b = 10 and 0.74 at b = 15, while ERB's is 4.75, 4.63
#    and 4.64.
#
#    </details>
