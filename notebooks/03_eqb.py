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
# # 3. EQB: bootstrapping the critic with the expert's next action
#
# **Learning objectives.** After this notebook you can
# - derive the critic target of expert Q bootstrapping (EQB) from a policy that mixes the
#   learner's and the expert's next action: its closed-form weight and its log-sum-exp value,
#   and check both numerically;
# - state the bounds of the soft maximum and what they guarantee for the target;
# - use the $\eta_\pi$ slider to say whether EQB helps more with a slow or with a fast policy;
# - read which part of EQB does the work on the tree, and what it accelerates on MuJoCo's
#   Hopper task.
#
# **Prerequisites.** Notebooks 1 and 2 (SAC's critic target, ERB's batches and the expert's next
# action they carry); the softmax and the log-sum-exp function.

# %% [markdown]
# SAC's critic target (Eq. 1) values the next state $s'$ with the action the **policy** would
# take there,
#
# $$
# y(r, s', d) = r + \gamma (1-d)
#   \left(Q_m(s', \tilde a') - \alpha \log \pi(\tilde a' \mid s')\right),
#   \qquad \tilde a' \sim \pi(\cdot \mid s').
# $$
#
# Here $Q_m$ is the critic the target reads (in the paper the smaller of two target critics,
# $Q_m = \min_{i=1,2} Q_{\text{targ},i}$, Eq. 5; in the toy its one $Q$ table), $\alpha$ the entropy
# weight, $\gamma$ the discount and $d = 1$ when the episode ends at $s'$.
#
# If the policy lags behind its critic, $\tilde a'$ is a poor action, the target is too low, the
# critic learns values that are too low, and the policy gets weak signals in return. On an
# expert transition we know a better action: the expert's next action $a'_E$.
# **Expert Q bootstrapping** (EQB, Section 5) uses both.
#
# This notebook derives EQB's target, checks the closed form numerically, and then shows with
# the main slider, the policy learning rate $\eta_\pi$, when EQB helps most: when the policy is
# slow.

# %%
from toytree import course, course_curves, meta_policy, plots

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## The meta-policy
#
# At $s'$ the policy proposes $\tilde a'$ and the expert $a'_E$. Consider the **meta-policy** that
# plays $\tilde a'$ with probability $w$ and $a'_E$ with probability $1 - w$, and value it the
# way SAC values a policy, with the entropy bonus of its choice (Section 5.1, Eq. 9):
#
# $$
# \begin{aligned}
# V_{\text{EQB}}(s') = \max_w \Big[ & w\left(Q_m(s', \tilde a') - \alpha \log w\right) \\
#   & + (1-w)\left(Q_m(s', a'_E) - \alpha \log(1-w)\right)\Big].
# \end{aligned}
# $$
#
# Setting the derivative in $w$ to zero (the appendix, Eq. 20-21) gives a logistic weight,
#
# $$
# w = \frac{1}{1 + e^{(Q_m(s', a'_E) - Q_m(s', \tilde a'))/\alpha}},
# $$
#
# and substituting it back gives the log-sum-exp value of Eq. 6 and 10:
#
# $$
# V_{\text{EQB}}(s', \tilde a', a'_E)
#   = \alpha \log\left(e^{Q_m(s', a'_E)/\alpha} + e^{Q_m(s', \tilde a')/\alpha}\right).
# $$
#
# The critic's target on expert transitions becomes $y_E = r + \gamma(1-d)\,V_{\text{EQB}}$
# (Eq. 4), and SAC's $y$ stays everywhere else (Eq. 7).
#
# Each dot below is the closed form (Eq. 21 for $w$, Eq. 10 for the value) on the objective it
# maximises. When the expert's action is worth more, $w$ moves towards the expert; when the two
# are equal, $w = 1/2$ and the value is the larger Q plus $\alpha \log 2$ (the first and the third
# line of the brute-force check below show both).

# %%
course.show(plots.meta_policy_figure(q_policy=1.0, q_gaps=[-1.0, 0.0, 1.0, 2.0], alpha=1.0))

# %% [markdown]
# ## Checking the closed form by brute force
#
# No calculus: evaluate the objective of Eq. 9 on 200,000 values of $w$ and take the largest.
# `recipes.eqb_mixing_weight` and `recipes.eqb_value` are the functions the toy learner and
# `mujoco_exp` both call.

# %%
import numpy as np

from toytree import recipes

checks = []
for q_policy, q_expert, alpha in [
    (1.3, 2.1, 1.0),
    (0.0, -3.0, 0.2),
    (5.0, 5.0, 1.0),
    (-2.0, 4.0, 2.5),
]:
    w_grid, v_grid = meta_policy.brute_force_meta_value(q_policy, q_expert, alpha)
    w_closed = float(recipes.eqb_mixing_weight(q_expert, q_policy, alpha))
    v_closed = float(recipes.eqb_value(q_expert, q_policy, alpha))
    checks.append((v_closed, v_grid))
    print(
        f"Q(a~')={q_policy:5.1f} Q(a'_E)={q_expert:5.1f} alpha={alpha}: "
        f"w {w_closed:.5f} (grid {w_grid:.5f}), V {v_closed:.6f} (grid {v_grid:.6f})"
    )
worst = max(abs(closed - grid) for closed, grid in checks)
print(f"largest gap between closed form and brute force: {worst:.1e}")

# %% [markdown]
# The appendix first derives the value with the policy's densities kept inside,
# $-\alpha \log \pi(\tilde a' \mid s')$ and $-\alpha \log \pi(a'_E \mid s')$ (Eq. 19 and 22), and
# then drops them because that worked better (Eq. 10). The same brute force checks the kept form,
# `recipes.eqb_value_with_entropy`:

# %%
logp_policy, logp_expert = -0.5, -2.0
w_grid, v_grid = meta_policy.brute_force_meta_value(
    1.3, 2.1, 0.2, logp_policy=logp_policy, logp_expert=logp_expert
)
v_kept = float(recipes.eqb_value_with_entropy(2.1, logp_expert, 1.3, logp_policy, 0.2))
print(f"with the entropy terms: closed form {v_kept:.6f}, brute force {v_grid:.6f}")

# %% [markdown]
# Two properties of the value itself. It is a *soft maximum*: never below the better of the two
# actions and at most $\alpha \log 2$ above it. And it is computed with `logaddexp`, so it stays
# exact where a literal $e^{Q/\alpha}$ overflows. Both are properties of one target value, not
# a promise about a learner built on it: on Hopper the paper's EQB reaches 90% of the expert's
# **deterministic return** (the true return of the policy playing its mean action, with no
# sampling noise, averaged over the evaluation episodes) and does not stay there (the Hopper
# table at the end of this notebook prints how often it does; notebook 6 prints its critic
# loss).

# %%
q_e, q_pi = np.array([3.0, -1.0, 1e6, -1e6]), np.array([2.0, -1.0, 1e6 - 1.0, -1e6])
v = recipes.eqb_value(q_e, q_pi, alpha=1.0)
print("V_EQB:", v)
print(
    "max(Q) <= V <= max(Q) + alpha log 2:",
    bool(np.all((v >= np.maximum(q_e, q_pi)) & (v <= np.maximum(q_e, q_pi) + np.log(2)))),
)

# %% [markdown]
# ## The main slider: how fast the policy can follow its critic
#
# In the toy the policy is a separate softmax that climbs the critic with step size $\eta_\pi$
# (Eq. 15). $\eta_\pi$ is the paper's "optimization difficulty knob": a small $\eta_\pi$ is a policy
# that cannot keep up with its critic, like an actor network on a hard $Q$ surface. The slider is
# logarithmic, from $10^{-4}$ to $10^{-1}$; the paper shows $10^{-2}, 10^{-3}, 10^{-4}$.
#
# What to look at: start at the slow end, $\eta_\pi = 10^{-4}$, and compare ERB with ERB+EQB
# (the cell after the slider looks inside both). Then slide right. Does EQB's lead shrink as the
# policy gets faster, and is MaxEntIRL behind everywhere? Do not guess: the cell after that
# measures both, at every position.
#
# All positions are computed first (5 seeds each, cached); moving the slider only redraws.

# %%
import ipywidgets as widgets

from toytree import ToyConfig

SEEDS = course.sized(5, 2)
METHODS = ["maxentirl", "erb", "erb+eqb"]
base = ToyConfig(iterations=course.sized(300, 30))
eta_slider = widgets.FloatLogSlider(
    value=1e-4,
    base=10,
    min=course.sized(-4, -4),
    max=course.sized(-1, -2),
    step=course.sized(0.5, 1.0),
    description="η<sub>π</sub>",
    description_allow_html=True,
    readout_format=".1e",
)
ETAS = course.log_slider_positions(eta_slider)


def eta_config(eta: float) -> ToyConfig:
    return base.with_(policy_lr=course.snap_log(eta, eta_slider))


course.precompute(ETAS, lambda eta: course_curves.method_curves(eta_config(eta), METHODS, SEEDS))
eta_panel = course.SliderPanel(
    eta_slider,
    lambda eta: plots.comparison_drawing(
        eta_config(eta), METHODS, SEEDS, f"b = 10, $\\eta_\\pi$ = {eta:.1e}"
    ),
)
eta_panel

# %% [markdown]
# At the slow end ERB is far from the expert at the end of the run: its critic sees the expert's
# transitions, but its targets on the path use the policy's own next actions, which are still far
# from the expert's, so the values it learns along the path stay lower than ERB+EQB's.
# ERB+EQB's targets on expert states use the expert's next action whenever that is worth more,
# so its critic rises higher along the path and pulls the slow policy further left, from the top
# of the path down. The cell compares the two on seed 0 at the end of the run, level by level
# (at the last level the next node is a leaf, where EQB changes nothing).

# %%
from toytree import TreeMDP, expert_return, train

slow = eta_config(ETAS[0])
path = TreeMDP(branching=slow.branching, depth=slow.depth).first_node[: slow.depth]
inside = {}
for method in ("erb", "erb+eqb"):
    result = train(slow, method, seed=0, snapshot_iterations=(slow.iterations,))
    snapshot = result.snapshots[slow.iterations]
    inside[method] = (snapshot.values("q", path)[:, 0], snapshot.policy(path)[:, 0])
    print(
        f"{method:8s} eta_pi {slow.policy_lr:.0e}, iteration {slow.iterations}: true return "
        f"{result.returns[-1]:.2f} of {expert_return(slow):g}; along the path Q(left) "
        f"{inside[method][0].round(2)}, pi(left) {inside[method][1].round(2)}"
    )
q_higher = np.flatnonzero(inside["erb+eqb"][0] > inside["erb"][0] + 0.01)
further_left = np.flatnonzero(inside["erb+eqb"][1] > inside["erb"][1] + 0.01)
print(
    f"ERB+EQB's Q(left) is higher than ERB's at levels {q_higher.tolist()}, its policy further "
    f"left at levels {further_left.tolist()} (levels 0-{len(path) - 1}, 0 the root)"
)

# %% [markdown]
# The numbers behind the slider, every position at once: the final true return of each method,
# EQB's advantage over ERB, and for how many of the iterations ERB+EQB's mean curve is below
# ERB's. The sentences under the table are computed from it.

# %%
advantage, behind, maxent_gap = {}, {}, {}
for eta in ETAS:
    runs = {m: course_curves.curves(eta_config(eta), m, SEEDS) for m in METHODS}
    finals = {m: c[:, -1].mean() for m, c in runs.items()}
    advantage[eta] = finals["erb+eqb"] - finals["erb"]
    behind[eta] = int((runs["erb+eqb"].mean(0) < runs["erb"].mean(0)).sum())
    maxent_gap[eta] = finals["erb"] - finals["maxentirl"]
    print(
        f"eta_pi {eta:.1e}: "
        + "  ".join(f"{m} {v:.2f}" for m, v in finals.items())
        + f"   erb+eqb - erb = {advantage[eta]:+.2f}, erb+eqb below erb in {behind[eta]} of "
        f"{runs['erb'].shape[1]} iterations"
    )
largest, smallest = max(advantage, key=advantage.get), min(advantage, key=advantage.get)
shrinks = all(advantage[a] >= advantage[b] for a, b in zip(ETAS, ETAS[1:], strict=False))
print(
    f"\nEQB's final advantage is largest at eta_pi {largest:.1e} ({advantage[largest]:+.2f}) "
    f"and smallest at {smallest:.1e} ({advantage[smallest]:+.2f}); it "
    + ("shrinks steadily" if shrinks else "does not shrink steadily")
    + " as eta_pi grows."
)
closest = min(maxent_gap, key=maxent_gap.get)
print(
    f"MaxEntIRL ends behind ERB at every position: {all(g > 0 for g in maxent_gap.values())}; "
    f"closest at eta_pi {closest:.1e}, where ERB - MaxEntIRL = {maxent_gap[closest]:+.2f}."
)

# %% [markdown]
# The paper's Figure 2 draws the tree's grid of branching factors and policy learning rates (the
# text gives no iteration budget; our full grid, `ToyConfig`'s default, runs 1000 iterations),
# and its text (Section 6) says: "When the
# policy is able to effectively maximize the Q function, the effect of EQB diminishes. On the
# other hand, when the policy is unable to effectively maximize the Q function, EQB
# significantly accelerates learning." It gives no iteration counts for the tree. The claims report
# (`python -m toytree claims`, its committed output `results/toytree/claims.txt`) turns the
# second sentence into claim (a), checked on the toy's full grid, and the first into claim (b);
# the box quotes claim (a). Its rule uses **T90**, the first iteration at which a run's true
# return reaches 90% of the expert's, and asks ERB to take at least 1.5 times as many
# iterations as ERB+EQB.

# %%
from toytree.reproduction import parse_claims

claims = parse_claims((course.repo_root() / "results" / "toytree" / "claims.txt").read_text())
claim_a = next(c for c in claims.claims if c.key == "a")
course.paper_vs_toy(
    f"{claim_a.statement} (checked as: {claim_a.rule}).",
    [*claim_a.measured, "verdict: " + ("PASS" if claim_a.passed else "FAIL")],
)

# %% [markdown]
# Where the toy falls short of the 1.5 times, EQB's gain shows instead in how high the curve is
# along the way: the area under the curve, the mean return over the iterations as a share of the
# expert's (AUC in the report). Claim (b) of the same report uses it; the next cell prints its
# measured lines and sets them beside the slider's table above, which measures something else.

# %%
claim_b = next(c for c in claims.claims if c.key == "b")
print(f"claim (b): {claim_b.statement} -> {'PASS' if claim_b.passed else 'FAIL'}")
for line in claim_b.measured:
    print("  " + line)
paper_etas = [eta for eta in ETAS if any(abs(eta - e) < 1e-12 for e in (1e-4, 1e-3, 1e-2))]
print(
    "\nThe two measures differ"
    + (", and so do their verdicts" if claim_b.passed != shrinks else "")
    + f". Claim (b): the lead in area over {ToyConfig().iterations} iterations at the paper's "
    "three values of eta_pi. The slider's table: the lead in final "
    f"return after {base.iterations} iterations at {len(ETAS)} values; at the paper's three it "
    "is "
    + ", ".join(f"{advantage[eta]:+.2f} ({eta:.0e})" for eta in paper_etas)
    + f"; over all {len(ETAS)} it "
    + (
        "shrinks steadily."
        if shrinks
        else f"falls to its smallest at {smallest:.0e} and is {advantage[ETAS[-1]]:+.2f} at "
        f"{ETAS[-1]:.0e}: it does not shrink steadily."
    )
)
runner_up = max(abs(advantage[e]) for e in ETAS if e != largest)
print(
    "Both put the largest lead at the slowest policy: "
    f"{largest == min(ETAS) and claim_b.passed} (the table's "
    f"{advantage[largest]:+.2f}, {advantage[largest] / runner_up:.1f} times its next largest)."
)

# %% tags=["remove-cell"]
# A self-check for whoever runs the notebook (left out of the book): redraw times, and the
# slider put back where the text left it.
start = eta_panel.slider.value
eta_panel.slider.value = ETAS[-1]
eta_panel.slider.value = start
print(f"{len(eta_panel.redraw_seconds)} redraws, slowest {max(eta_panel.redraw_seconds):.3f} s")

# %% [markdown]
# ## Why it works, and what the policy's action does in it
#
# On an expert transition, EQB's target is at least the expert's next action's value: the
# critic can rise along the path as fast as $\eta_Q$ allows, whatever the policy does, and the
# policy then climbs a critic that already points down the path. The policy's action stays in
# the soft maximum, but it can only *raise* the value: $V_{\text{EQB}} \ge \max(Q_m(s', a'_E),
# Q_m(s', \tilde a'))$ (the cell with the soft-maximum bounds above checks it). Where the policy
# has found an action worth more than the expert's recorded one, the target follows the policy.
# An overestimated $Q_m(s', a'_E)$ is never pulled back by it; only the critic's own updates at
# $(s', a'_E)$ can correct that.
#
# ## Which part of EQB does the work?
#
# Write $\alpha_E$ for the $\alpha$ inside $V_{\text{EQB}}$, the temperature of the soft maximum on
# expert rows: the toy uses $\alpha_E = \alpha = 1$, and the paper's MuJoCo runs set $\alpha_E = 1$
# while SAC's own $\alpha$ is 0.2 (its Appendix B). EQB changes two things on expert rows: it
# values $s'$ with the expert's next action $a'_E$ whenever that is worth more, and its soft
# maximum adds up to $\alpha_E \log 2$ on top of the larger value (at most
# $\log 2 \approx 0.69$ per step with $\alpha_E = 1$). Which one makes EQB
# fast? `python -m toytree eqb-study` runs each ablation (one `ToyConfig` change each) at the
# paper's grid, 1000 iterations and 5 seeds; the cell reads the committed results
# (`results/toytree/eqb_study.csv`). "hard-max" keeps $a'_E$ without the bonus; "sac-plus-bonus"
# keeps the bonus without $a'_E$ (SAC's own target plus $\alpha_E \log 2$).

# %%
import csv

study = {}
with open(course.repo_root() / "results" / "toytree" / "eqb_study.csv", newline="") as f:
    for row in csv.DictReader(f):
        key = (int(row["branching"]), float(row["policy_lr"]), row["variant"])
        study.setdefault(key, []).append(float(row["auc"]))
STUDY_VARIANTS = [
    "maxentirl",
    "erb",
    "paper",
    "hard-max",
    "minus-log2",
    "sac-plus-bonus",
    "entropy-kept",
    "policy-entropy-kept",
]
auc_of = {k: float(np.mean(v)) for k, v in study.items()}
ETA_GRID = (1e-4, 1e-3, 1e-2)
for b in (10, 15):
    for eta in ETA_GRID:
        print(
            f"b = {b}, eta_pi {eta:.0e}: "
            + "  ".join(f"{v} {auc_of[(b, eta, v)]:.3f}" for v in STUDY_VARIANTS)
        )
b, eta = 15, 1e-4
gain = auc_of[(b, eta, "paper")] - auc_of[(b, eta, "erb")]
from_action = auc_of[(b, eta, "hard-max")] - auc_of[(b, eta, "erb")]
from_bonus = auc_of[(b, eta, "sac-plus-bonus")] - auc_of[(b, eta, "erb")]
print(
    f"\nAt b = {b}, eta_pi = {eta:.0e} (area under the curve, share of the expert's): EQB gains "
    f"{gain:+.3f} over ERB; a'_E without the bonus (hard max) gains {from_action:+.3f} "
    f"({from_action / gain:.0%} of it), the bonus without a'_E {from_bonus:+.3f} "
    f"({from_bonus / gain:.0%})."
)
ABLATIONS = ["hard-max", "minus-log2", "sac-plus-bonus"]
for branching in (10, 15):
    area = {v: auc_of[(branching, eta, v)] for v in ["erb", "paper", *ABLATIONS]}
    kept = {v: (area[v] - area["erb"]) / (area["paper"] - area["erb"]) for v in ABLATIONS}
    print(
        f"b = {branching}, eta_pi {eta:.0e}: share of EQB's gain each keeps: "
        + ", ".join(f"{v} {s:.0%}" for v, s in kept.items())
        + f"\n  a'_E alone (hard max) keeps most of it: {kept['hard-max'] > 0.5}; the bonus alone "
        f"keeps less than a'_E alone: {0 < kept['sac-plus-bonus'] < kept['hard-max']}; each "
        f"keeps part of it (more than none, less than all): {all(0 < s < 1 for s in kept.values())}"
    )
by_eta = {
    branching: {
        e: auc_of[(branching, e, "paper")] - auc_of[(branching, e, "erb")] for e in ETA_GRID
    }
    for branching in (10, 15)
}
print(
    "EQB's gain over ERB by eta_pi: "
    + "; ".join(
        f"b = {br}: " + ", ".join(f"{e:.0e} {g:+.3f}" for e, g in gains.items())
        for br, gains in by_eta.items()
    )
    + " -> largest at the slowest policy at both b: "
    f"{all(max(g, key=g.get) == min(ETA_GRID) for g in by_eta.values())}"
)

# %% [markdown]
# On the tree the expert's next action does most of the work at the slow policy, where EQB
# matters most; the bonus alone helps less (the last lines above).
#
# ## The same question on Hopper
#
# `results/mujoco/Hopper-v5-eqb-stability/` runs the same ablations in `mujoco_exp` on
# Hopper-v5 (MaxEntIRL, 2 seeds per variant, 20 iterations queued per run; the table prints how
# many iterations each variant has so far; notebook 6 has the full study and its diagnostics).
# The measure there is speed *and* staying: the first iteration at 90% of the expert's
# deterministic return, and the share of the later iterations still at 90%.

# %%
import contextlib

from mujoco_exp.report import stays_fraction
from mujoco_exp.results import first_reach, load_groups

hopper = {}
study_dir = course.repo_root() / "results" / "mujoco" / "Hopper-v5-eqb-stability"
if any(study_dir.glob("*/seed*/metrics.csv")):
    with contextlib.chdir(course.repo_root()):
        for g in load_groups([str(study_dir)]):
            level = 0.9 * g.expert
            firsts = [first_reach(c, level) for c in g.det]
            stays = [stays_fraction(c, level) for c in g.det]
            hopper[g.method] = (firsts, stays, g.det.shape[1])
            print(
                f"{g.method:46s} {g.det.shape[1]:2d} it.: first at 90% "
                + ", ".join("never" if np.isnan(f) else f"{f:.0f}" for f in firsts)
                + "; stays "
                + ", ".join("-" if np.isnan(v) else f"{v:.0%}" for v in stays)
            )
else:
    print("The Hopper study has no runs yet.")

# %% [markdown]
# Read the two sets of numbers side by side: on the tree (at $\eta_\pi = 10^{-4}$, the shares
# printed under the tree's table) the bonus without $a'_E$ (`sac-plus-bonus`) and the
# soft maximum without its bonus (`hard-max`, `minus-log2`) each keep part of EQB's gain, and the
# expert's action keeps most of it. The Hopper table above says
# for each variant whether it gets to the expert at all and whether it stays; the study's README
# (`results/mujoco/Hopper-v5-eqb-stability/README.md`) says what the two disagree on, with
# these numbers.
#
# ## What EQB accelerates on Hopper: the policy, or the reward?
#
# Inverse RL is meant to learn a *reward*. ERB+EQB's policy on Hopper reaches the expert within
# a few iterations, but its reward can be judged only apart from that policy: by training a
# fresh SAC on a frozen snapshot of it, with no demonstrations and neither recipe
# (`results/mujoco/Hopper-v5-reward/`, notebook 6 has the study). The cell prints, for each
# committed transfer run, the IRL run's own policy at the snapshot's iteration beside what the
# fresh SAC reaches on that reward.

# %%
import csv

from mujoco_exp.transfer import shipped_expert_return, transfer_results

transfer_rows = []
reward_dir = course.repo_root() / "results" / "mujoco" / "Hopper-v5-reward"
headline_dir = course.repo_root() / "results" / "mujoco" / "Hopper-v5-fixed"
if reward_dir.exists():
    expert = shipped_expert_return("Hopper-v5")
    for r in transfer_results(reward_dir):
        if r.method is None:
            continue
        source = headline_dir / r.method.split("/")[1] / f"seed{r.source_seed}" / "metrics.csv"
        if not source.exists():
            print(f"{r.method} seed {r.source_seed}: its IRL run is not committed")
            continue
        with open(source) as f:
            own = float(list(csv.DictReader(f))[r.source_iteration - 1]["det_return_mean"])
        transfer_rows.append((r.method, r.source_iteration, own / expert, r.final / expert))
        print(
            f"{r.method:20s} seed {r.source_seed}, reward of iteration {r.source_iteration}: its "
            f"own policy {own / expert:.0%} of the expert; a fresh SAC on that reward, after "
            f"{r.steps} steps, {r.final / expert:.0%}" + ("" if r.finished else " (still going)")
        )
if not transfer_rows:
    print("No transfer run is committed yet.")

# %% [markdown]
# With the runs committed so far (seeds 3 and 4, one SAC seed per reward), the lines read:
# after 10 iterations ERB+EQB's own policy is at the expert's level on both seeds and
# MaxEntIRL's far below it (about a third on seed 3, a tenth on seed 4), yet a fresh SAC learns
# as much from either reward: about a third of the expert on seed 3, standing in place, and more
# than half on seed 4, hopping forward. How much the reward of iteration 10 teaches is the
# seed's, not EQB's. After 60 iterations ERB+EQB's own policy is at the expert's level on seed 3
# and has fallen to a third on seed 4, and a fresh SAC learns less from its reward than from
# MaxEntIRL's on both seeds: little more than a third against about two thirds on seed 3, about
# two thirds against nearly nine tenths on seed 4. EQB accelerates the *policy*; the reward
# learns no faster with it, and by iteration 60 it teaches less. Two seeds are few, but they
# agree on this.
#
# ## Try this
#
# Each item has a hint and a worked solution; open them after you have tried. The numbers in the
# solutions were measured with the package at the settings shown, and they are deterministic for
# the given seeds.
#
# 1. Use `base = ToyConfig(branching=15, ...)`: is EQB's advantage at $\eta_\pi = 10^{-4}$ larger
#    or smaller than at $b = 10$?
#
#    <details><summary>Hint</summary>
#
#    Decide first what "advantage" means: the difference of the final returns, their ratio, or
#    the area under the curve over a longer run. At b = 15 both learners earn less, so the
#    answers can differ.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#
#    for b in (10, 15):
#        config = ToyConfig(branching=b, policy_lr=1e-4, iterations=300)
#        erb = course_curves.curves(config, "erb", 5)[:, -1].mean()
#        eqb = course_curves.curves(config, "erb+eqb", 5)[:, -1].mean()
#        print(f"b = {b}: erb {erb:.2f}, erb+eqb {eqb:.2f}, "
#              f"advantage {eqb - erb:+.2f} ({eqb / erb:.1f} times ERB's return)")
#    ```
#
#    After 300 iterations (5 seeds) EQB's lead in final return is *smaller* at b = 15: +1.08
#    (ERB 0.17, ERB+EQB 1.25) against +1.71 at b = 10 (ERB 0.42, ERB+EQB 2.12). Relative to ERB
#    it is larger: 7.4 times ERB's return at b = 15, 5.1 times at b = 10. Over a longer run the
#    committed study (`results/toytree/eqb_study.txt`, 1000 iterations, area under the curve as
#    a share of the expert's return) finds the lead larger at b = 15: 0.530 against ERB's 0.425
#    (+0.105), where b = 10 gives 0.582 against 0.501 (+0.081). So say which measure and budget
#    you mean.
#
#    </details>
#
# 2. `ToyConfig(eqb_value="entropy-kept", ...)` uses the appendix's value with the entropy
#    terms (Eq. 22) instead of Eq. 10. Compare the final returns at the slowest policy.
#
#    <details><summary>Hint</summary>
#
#    At η_π = 1e-4 the policy stays close to uniform over the 10 actions. What is
#    −α log π(a | s') for every action then, and what does the entropy-kept value add on top of
#    Eq. 10?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import ToyConfig, course_curves
#
#    base = ToyConfig(policy_lr=1e-4, iterations=300)
#    print(f"erb {course_curves.curves(base, 'erb', 5)[:, -1].mean():.2f}")
#    for value in ("soft-max", "entropy-kept"):
#        finals = course_curves.curves(base.with_(eqb_value=value), "erb+eqb", 5)[:, -1]
#        print(f"erb+eqb with {value:12s}: {finals.mean():.2f} +- {finals.std():.2f}")
#    ```
#
#    At η_π = 1e-4 the entropy-kept value ends at 3.59 ± 0.00 against 2.12 ± 0.01 for the
#    paper's value (ERB: 0.42). While the policy is nearly uniform, −α log π is about
#    log 10 = 2.30 for both actions, so Eq. 22 adds about 2.30 per step to the targets on expert
#    rows, more optimism than the soft maximum's at most log 2 = 0.69; on the tree, where nothing
#    generalises, that optimism only pulls the values along the path up faster. The committed
#    study agrees (`results/toytree/eqb_study.txt`: area 0.670 against 0.582 at b = 10). On
#    Hopper the same variant diverges within a few iterations
#    (`results/mujoco/Hopper-v5-eqb-stability/README.md`).
#
#    </details>
#
# 3. Change `alpha_expert` (the $\alpha$ inside $V_{\text{EQB}}$) to 0.1 and to 10. Which limit
#    makes EQB a hard maximum, and which turns it into a plain average plus $\alpha \log 2$?
#
#    <details><summary>Hint</summary>
#
#    Try the closed form first: `recipes.eqb_value(2.0, 1.0, alpha)` for alpha 0.1, 1 and 10,
#    and compare it with max(2, 1) = 2 and with the average 1.5 plus alpha log 2. Then train
#    `erb+eqb` with `base.with_(alpha_expert=...)` at the slowest policy.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    import numpy as np
#
#    from toytree import ToyConfig, course_curves, recipes
#
#    base = ToyConfig(policy_lr=1e-4, iterations=300)
#    for alpha_e in (0.1, 1.0, 10.0):
#        v = float(recipes.eqb_value(2.0, 1.0, alpha_e))  # Q(a'_E) = 2, Q(a~') = 1
#        finals = course_curves.curves(base.with_(alpha_expert=alpha_e), "erb+eqb", 5)[:, -1]
#        print(f"alpha_E {alpha_e:4.1f}: V_EQB(2, 1) = {v:.4f} (max 2, mean + alpha_E log 2 = "
#              f"{1.5 + alpha_e * np.log(2):.4f}); final return {finals.mean():.2f}")
#    ```
#
#    A small α_E gives the hard maximum: V_EQB(2, 1) = 2.0000 at α_E = 0.1 (2.3133 at 1). A
#    large α_E gives the average plus α_E log 2: 8.4440 at α_E = 10, against 1.5 + 10 log 2 =
#    8.4315 (the rest, (Q_E − Q_π)² / (8 α_E), vanishes as α_E grows). On the tree at
#    η_π = 1e-4 the final return of ERB+EQB is 1.80 at α_E = 0.1, 2.12 at 1 and 4.58 at 10: the
#    large α_E adds up to 10 log 2 = 6.9 to every target on an expert row, and on the tree that
#    optimism only speeds the learner up (on Hopper, notebook 6, the optimistic part of EQB is
#    what its critic drifts with).
#
#    </details>
#
# 4. In the brute-force cell, put the expert's Q far below the policy's: what does the
#    meta-policy do then, and what does that protect the critic from?
#
#    <details><summary>Hint</summary>
#
#    Add a row such as `(1.0, -5.0, 1.0)` to the list of the brute-force cell, and recall the
#    bounds of the soft maximum: never below the better of the two Q values.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    from toytree import meta_policy, recipes
#
#    q_policy, q_expert, alpha = 1.0, -5.0, 1.0
#    w_grid, v_grid = meta_policy.brute_force_meta_value(q_policy, q_expert, alpha)
#    w_closed = float(recipes.eqb_mixing_weight(q_expert, q_policy, alpha))
#    v_closed = float(recipes.eqb_value(q_expert, q_policy, alpha))
#    print(f"w {w_closed:.5f} (grid {w_grid:.5f}), V {v_closed:.6f} (grid {v_grid:.6f})")
#    ```
#
#    With Q(ã') = 1 and Q(a'_E) = −5 the meta-policy plays the policy's action with weight
#    w = 0.99753 (the grid agrees) and the value is 1.002476, the policy's Q plus a negligible
#    log(1 + e^−6) = 0.0025. The meta-policy simply ignores an expert action that the critic
#    values poorly, so a bad or outdated demonstration (or an expert next action that the
#    current learned reward does not favour) can never pull the target below what the policy's
#    own action is worth: V_EQB ≥ max(Q(a'_E), Q(ã')).
#
#    </details>
