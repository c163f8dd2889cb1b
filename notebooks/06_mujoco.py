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
# # 6. MuJoCo: the same recipes on continuous control
#
# **Learning objectives.** After this notebook you can
# - check that `mujoco_exp`, the repository's MuJoCo package, runs the very same recipe code as
#   the tree (`toytree.recipes`);
# - read the shipped Hopper results the way the paper's tables count them (iterations to 50%,
#   70% and 90% of the expert), and the stability study that asks whether a learner stays there;
# - say what a learned reward is worth to a fresh learner trained on it;
# - start a short live run and read its report.
#
# **Prerequisites.** Notebooks 2 and 3 (ERB and EQB); SAC with neural networks (an actor, two
# critics, an entropy temperature) at the level of the paper's Section 3.

# %% [markdown]
# The tree taught us *why* the recipes help. The paper's headline results are on MuJoCo
# (Section 7): SAC as the inner loop of MaxEntIRL and $f$-IRL, with a neural reward $r(s)$, and
# ERB and EQB added in a few lines. `mujoco_exp` is this repository's version, on gymnasium's
# MuJoCo v5 tasks. This notebook shows that it runs the very same recipe code, the shipped
# results and experts, and a short live run.

# %%
from toytree import course

SMOKE = course.smoke_mode()
print("smoke mode" if SMOKE else "full size")

# %% [markdown]
# ## One recipe module for both
#
# `mujoco_exp` does not reimplement ERB or EQB: its SAC calls the functions of
# `toytree.recipes` on torch tensors, the same ones the tabular toy calls on numpy arrays. On a
# continuous action space EQB's two "discrete choices" are the policy's sampled next action and
# the expert's recorded next action, both valued by the twin target critics (Eq. 5-6).

# %%
import torch

import mujoco_exp.irl
import mujoco_exp.sac
from toytree import recipes

print(
    "mujoco_exp's critic target is toytree's:",
    mujoco_exp.sac.bootstrapped_target is recipes.bootstrapped_target,
)
print("mujoco_exp's ERB batches are toytree's: ", mujoco_exp.irl.erb_batch is recipes.erb_batch)
q_expert, q_policy = torch.tensor([3.0, -1.0]), torch.tensor([2.0, -1.0])
print("V_EQB on torch tensors:", recipes.eqb_value(q_expert, q_policy, alpha=1.0))
print("V_EQB on numpy arrays: ", recipes.eqb_value(q_expert.numpy(), q_policy.numpy(), alpha=1.0))

# %% [markdown]
# ## The shipped experts
#
# The paper's experts are SAC trained on the true reward. Nothing can be downloaded here, so
# the repository trains its own (`python -m mujoco_exp train-expert`, then `demos`) and ships
# them under `experts/`, with each expert's returns in the demonstrations' metadata: the
# demonstrations' own average return, which every level below is a share of (as the paper's
# levels are shares of its Table 2, "Average Demonstration Performance"), and a fresh
# evaluation of the expert's deterministic and stochastic policies.

# %%
import json

ROOT = course.repo_root()
experts, expert_level = {}, {}
for meta_path in sorted((ROOT / "experts").glob("*/demos.json")):
    meta = json.loads(meta_path.read_text())
    experts[meta["env"]] = meta_path.with_suffix(".npz")
    expert_level[meta["env"]] = meta["demo_return_mean"]
    print(
        f"{meta['env']:28s} demonstrations' return {meta['demo_return_mean']:9.1f}, "
        f"fresh evaluation: deterministic {meta['expert_det_return_mean']:9.1f}, "
        f"stochastic {meta['expert_stoch_return_mean']:9.1f}, "
        f"{meta['episodes']} demonstration episodes, "
        f"trained {meta['expert_training_steps']:,d} steps"
    )
if not experts:
    print("No expert is shipped yet (experts/*/demos.npz): the live run below is skipped.")

# %% [markdown]
# ## The shipped results
#
# The paper's Tables 3, 1 and 4 count the iterations (5000 SAC environment steps each) until the
# deterministic return reaches 50%, 70% and 90% of the expert's, for MaxEntIRL alone, with ERB,
# and with ERB+EQB, over 5 seeds. `python -m mujoco_exp report` prints the same tables for the
# runs shipped under `results/mujoco/` (each folder's README says what it is and how it was run),
# with each seed's number and the speed-up over the baseline. Hopper runs take hours: each
# study's heading gives the core-hours its runs recorded (`iteration_s` in their metrics.csv,
# one core per run). The cell shows whatever is shipped.

# %%
import contextlib
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, Markdown, display

from mujoco_exp import studies as mj_studies
from mujoco_exp.report import report

shipped = ROOT / "results" / "mujoco"
studies = [
    readme.parent
    for readme in sorted(shipped.glob("*/README.md"))
    if mj_studies.holds_irl_runs(readme.parent)  # transfer studies: their own section below
]
for study in studies:  # one report per study: each folder is one experiment
    title = (study / "README.md").read_text().splitlines()[0].lstrip("# ")
    seconds, iterations, runs = mj_studies.committed_seconds(study)
    if runs:
        title += f" ({runs} runs, {iterations} iterations, {seconds / 3600:.1f} core-hours)"
    report_dir = Path(tempfile.mkdtemp(prefix="mujoco-report-"))
    with contextlib.chdir(ROOT):  # run configs name their demonstrations from the root
        text = report([str(study)], str(report_dir))
    # the tables as tables; the figure lines (paths of a temporary folder) become the figures
    tables = "\n".join(line for line in text.splitlines() if not line.startswith("figure: "))
    display(Markdown(f"## `results/mujoco/{study.name}`: {title}\n\n{tables}"))
    for figure in sorted(report_dir.glob("*.png")):
        display(Image(filename=str(figure)))
if not studies:
    print(
        "No IRL results are shipped yet (results/mujoco/ holds no run); they come from "
        "`python -m mujoco_exp sweep`."
    )

# %% [markdown]
# The expert-fraction study (`Hopper-v5-erb-fraction`) ends with batches of expert rows only
# (fraction 1, `erb@1`): there the return collapses and the critic loss explodes (its report
# above, and the cell below, which puts the fractions side by side), because no learner row ever
# pulls down the values of the states off the expert's path. Notebook 2 (`02_erb.ipynb`) moves
# the same expert fraction on the tree with its slider.

# %%
from mujoco_exp.results import FINAL_WINDOW, load_groups

fraction_dir = shipped / "Hopper-v5-erb-fraction"
if any(fraction_dir.glob("*/seed*/metrics.csv")):
    with contextlib.chdir(ROOT):
        fraction_groups = load_groups([str(fraction_dir)])
    end, loss = {}, {}
    for g in fraction_groups:
        end[g.method] = np.nanmean(g.det[:, -FINAL_WINDOW:]) / g.expert
        loss[g.method] = float(np.nanmean(g.metrics["loss_q"][:, -1]))
        print(
            f"{g.method:30s} {g.det.shape[1]} it.: last {FINAL_WINDOW} iterations at "
            f"{end[g.method]:.0%} of the expert's return, final critic loss {loss[g.method]:.3g}"
        )
    lowest, largest = min(end, key=end.get), max(loss, key=loss.get)
    others = max(v for m, v in loss.items() if m != largest)
    print(
        f"lowest return: {lowest}; largest critic loss: {largest}, "
        f"{loss[largest] / others:.1e} times the next largest"
    )
else:
    print("The expert-fraction study has no runs yet (results/mujoco/Hopper-v5-erb-fraction/).")

# %% [markdown]
# ## After EQB reaches the expert: the stability study
#
# On Hopper our runs of the paper's ERB+EQB reach 90% of the expert's return within a few
# iterations, sooner than the paper's run on Hopper-v2 (the `Hopper-v5-fixed` report above, and the
# first and the last line of the cell below), but the paper's tables only count the *first*
# iteration at a level. The study in
# `results/mujoco/Hopper-v5-eqb-stability/` asks whether it stays, and which part of EQB is
# responsible for what happens. Each variant is one documented option of
# `python -m mujoco_exp irl` (MaxEntIRL, 2 seeds, 20 iterations queued per run; the cell prints
# how many each run has so far):
#
# - `paper`: EQB as the paper writes it ($\alpha_E = 1$ on expert rows);
# - `no-next-action`: EQB with every $a'_E$ ignored, which is ERB bit for bit (a plumbing
#   check and the study's ERB reference);
# - `alpha-expert-0.2`: $\alpha_E = \alpha$;
# - `minus-log2` and `hard-max`: the soft maximum without its optimistic bonus;
# - `entropy-kept`: the appendix's value with the entropy terms (Eq. 22);
# - `frozen-reward`: the learned reward never updated, to separate reward drift from the critic;
# - `auto-alpha`: SAC's automatic temperature;
# - `sac-plus-bonus`: no $a'_E$ at all, SAC's own target on expert rows plus $\alpha_E \log 2$;
# - `policy-entropy-kept`: the paper's soft maximum, with SAC's $-\alpha \log \pi(\tilde a'|s')$
#   kept on the policy's action (added after the others, to test the reading below).
#
# For each variant the cell prints, per seed: the first iteration at 90% of the expert's
# deterministic return, the share of the later iterations still at 90% or above ("stays"), and
# the slope of the critic loss per iteration. The sentences after it are computed from them.

# %%
from mujoco_exp.report import loss_slope, stays_fraction
from mujoco_exp.results import first_reach, load_groups, paper_iterations

stability_dir = shipped / "Hopper-v5-eqb-stability"
stability = {}
if any(stability_dir.glob("*/seed*/metrics.csv")):
    with contextlib.chdir(ROOT):
        groups = load_groups([str(stability_dir)])
    for g in groups:
        level = 0.9 * g.expert
        firsts = [first_reach(c, level) for c in g.det]
        stays = [stays_fraction(c, level) for c in g.det]
        slopes = [loss_slope(loss) for loss in g.metrics["loss_q"]]
        stability[g.method] = {
            "seeds": len(g.seeds),
            "iterations": g.det.shape[1],
            "first": firsts,
            "stays": stays,
            "slopes": slopes,
        }
        n_iter = g.det.shape[1]
        print(
            f"{g.method:48s} {len(g.seeds)} seed{'s' if len(g.seeds) > 1 else ''} x "
            f"{n_iter} it.: first at 90% "
            + ", ".join(f"> {n_iter}" if np.isnan(f) else f"{f:.0f}" for f in firsts)
            + "; stays "
            + ", ".join("-" if np.isnan(v) else f"{v:.0%}" for v in stays)
            + "; critic-loss slope "
            + ", ".join(f"{v:+.2f}" for v in slopes)
        )
        # the policy's log-density at expert next states, and how far expert-row values have
        # drifted above learner-row values, over the last 5 iterations (means over seeds)
        logp_e = np.nanmean(g.metrics["expert_logp_next"][:, -5:])
        q_gap = np.nanmean(g.metrics["expert_q"][:, -5:] - g.metrics["learner_q"][:, -5:])
        stability[g.method].update(logp_expert=float(logp_e), q_gap=float(q_gap))
        print(
            f"{'':48s} last 5 it.: log pi(a~'|s') on expert rows {logp_e:+.2f}, "
            f"Q(expert rows) - Q(learner rows) {q_gap:+.1f}"
        )
    reached = {m: v for m, v in stability.items() if not np.isnan(v["first"]).any()}
    never = sorted(m for m, v in stability.items() if np.isnan(v["first"]).all())
    print(f"\nEvery seed reached 90% with: {', '.join(sorted(reached)) or 'none'}.")
    print(f"No seed reached 90% with: {', '.join(never) or 'none'}.")
    if reached:
        steadiest = max(reached, key=lambda m: np.mean(reached[m]["stays"]))
        print(
            f"Of those, the steadiest is {steadiest}: it stays at 90% in "
            f"{np.mean(reached[steadiest]['stays']):.0%} of the iterations after it gets there "
            "(mean over seeds)."
        )
    if "maxentirl/erb+eqb" in stability:
        paper_first, _ = paper_iterations(groups[0].env)["erb+eqb"][0.9]
        ours_first = stability["maxentirl/erb+eqb"]["first"]
        print(
            f"The paper's ERB+EQB (Hopper-v2) first reaches 90% at iteration {paper_first:.0f}; "
            "ours (the paper variant) at "
            + ", ".join("never" if np.isnan(f) else f"{f:.0f}" for f in ours_first)
            + f": sooner on every seed: {all(f < paper_first for f in ours_first)}."
        )
else:
    print("The stability study has no runs yet (results/mujoco/Hopper-v5-eqb-stability/).")

# %% [markdown]
# ### What happens after EQB reaches the expert, and why
#
# Three questions, each answered by a line the cell below computes from the runs above: which
# variants reach 90% on every seed; whether their critic loss climbs (a slope above 0.05 per
# iteration on every seed) while the others' stays flat; and whether freezing the learned reward
# changes either. The policy's log-density at the expert's next states and the gap between Q on
# expert rows and Q on learner rows (the "last 5 it." lines) say where the climb comes from:
# $V_{\text{EQB}}$ leaves SAC's $-\alpha \log \pi$ out on expert rows only, so as the policy
# narrows on the expert's states their values stop paying a penalty that learner rows still pay,
# and the soft maximum's bonus comes on top. `policy-entropy-kept` puts that penalty back on the
# policy's action: the last line compares its critic-loss slopes, and how it stays, with the
# paper's EQB.

# %%
if stability:
    climbs = {m: all(s > 0.05 for s in v["slopes"]) for m, v in stability.items()}
    every_seed = {m: not np.isnan(v["first"]).any() for m, v in stability.items()}
    print("reach 90% on every seed:", ", ".join(m for m in stability if every_seed[m]) or "none")
    print(
        "critic loss climbs on every seed:", ", ".join(m for m in stability if climbs[m]) or "none"
    )
    print(
        "reach 90% on every seed without a climbing loss:",
        ", ".join(m for m in stability if every_seed[m] and not climbs[m]) or "none",
    )
    pair = ("maxentirl/erb+eqb", "maxentirl/erb+eqb [frozen r]")
    if all(m in stability for m in pair):
        learned, frozen = (stability[m] for m in pair)
        print(
            "learned reward vs reward frozen at its initialisation: first at 90% "
            f"{learned['first']} vs {frozen['first']}; stays "
            + ", ".join(f"{v:.0%}" for v in learned["stays"])
            + " vs "
            + ", ".join(f"{v:.0%}" for v in frozen["stays"])
            + f"; log pi on expert rows {learned['logp_expert']:+.2f} vs "
            f"{frozen['logp_expert']:+.2f}; Q(expert) - Q(learner) {learned['q_gap']:+.1f} vs "
            f"{frozen['q_gap']:+.1f}"
        )
    pair = ("maxentirl/erb+eqb", "maxentirl/erb+eqb [policy-entropy-kept]")
    if all(m in stability for m in pair):
        paper_eqb, kept = (stability[m] for m in pair)
        print(
            "paper's EQB vs SAC's penalty kept on the policy's action: critic-loss slope "
            + ", ".join(f"{v:+.3f}" for v in paper_eqb["slopes"])
            + " vs "
            + ", ".join(f"{v:+.3f}" for v in kept["slopes"])
            + "; first at 90% "
            f"{paper_eqb['first']} vs {kept['first']}; stays "
            + ", ".join(f"{v:.0%}" for v in paper_eqb["stays"])
            + " vs "
            + ", ".join(f"{v:.0%}" for v in kept["stays"])
        )

# %% [markdown]
# Where the frozen reward reaches 90% as fast and drifts as far as the learned one, the learned
# reward is not what makes EQB fast on Hopper, nor what makes it drift: within these 20
# iterations ERB+EQB imitates through its critic's targets on the expert rows. With SAC's
# penalty kept on the policy's action, the critic loss climbs far slower and EQB still falls
# from the expert's level, and stays there less often: the dropped term explains most of the
# drift, not the fall. No variant that keeps the speed-up also stays, so the toolkit keeps the
# paper's EQB as its default.
#
# The study's README says what the study found when the README was written, with its numbers
# (the lines above are the folder as it is now, with any run added since); the figure of the
# diagnostics (critic loss, TD errors on expert and learner rows, Q, the EQB bonus actually
# added and the learned reward's contrast between expert and learner states) is the report's
# `Hopper-v5-diagnostics.png`, drawn above with the study's report.

# %% [markdown]
# ## What the learned reward is worth
#
# What inverse RL is for is the reward, one that trains a fresh agent. The runs above measure
# the *policy* that the IRL loop trains, and on Hopper ERB+EQB's policy reaches the expert
# before its learned reward has changed much. `Hopper-v5-reward` measures the reward itself, two
# ways (its README says why and what each can and cannot tell):
#
# - **reward transfer**: a fresh SAC (f-IRL's settings, no demonstrations, no ERB or EQB)
#   trained for 200k steps on a frozen snapshot of an IRL run's r(s), after 10 or 60 reward
#   updates, and evaluated on the task's true reward, beside the same SAC on the true reward;
# - **correlations**: how each snapshot's r(s) ranks a fixed set of states (the expert's, a
#   random policy's, a middling policy's) against the reward the task paid on arriving there.
#
# SQIL (Reddy et al., 2019) sits beside them, in the cell after the next one.

# %%
from mujoco_exp.reward_quality import quality_table
from mujoco_exp.transfer import transfer_report

reward_study = shipped / "Hopper-v5-reward"
with contextlib.chdir(ROOT):
    transfer_text = transfer_report([str(reward_study)], tempfile.mkdtemp(prefix="transfer-"), None)
    snapshots_at = shipped / "Hopper-v5-fixed"
    quality = (
        quality_table([str(snapshots_at)], str(reward_study / "states.npz"))
        if any(snapshots_at.rglob("reward/iter*.pt"))
        else []
    )
display(
    Markdown(transfer_text or "No transfer run is committed yet (`Hopper-v5-reward/queue.txt`).")
)
if quality:
    display(Markdown("Correlations of r(s) with the task's reward:\n\n" + "\n".join(quality)))

# %% [markdown]
# What the two tables say (seeds 3 and 4, one SAC seed per reward; notebook 3 puts each reward
# beside its IRL run's own policy). After 10 updates the rewards of ERB+EQB and of MaxEntIRL
# teach a fresh SAC the same return on each seed: about a third of the expert's on seed 3, which
# is what standing in place for 1000 steps earns, and more than half on seed 4, while the same
# SAC on the task's own reward (the "true reward" rows) gets past 90% of the expert in those
# 200k steps. The three rewards of a seed also rank the states alike by then (pooled Spearman
# 0.05, 0.06 and 0.05 on seed 3; 0.30, 0.30 and 0.29 on seed 4, for ERB+EQB, MaxEntIRL and
# ERB): the seed, not EQB, sets how far the reward has come. After 60 updates a fresh SAC
# learns less from ERB+EQB's reward than from MaxEntIRL's or ERB's on both seeds, although
# ERB+EQB's own policy is then at the expert's level on seed 3. The correlations follow the
# transfers only in part: on seed 3 the three rewards of iteration 60 rank the pooled states
# about alike (about 0.4) and part on the random policy's states, which ERB+EQB's ranks worst
# (-0.04 against +0.21 and +0.22); on seed 4 ERB+EQB's ranks the random policy's states best
# (+0.60 against +0.45 and +0.54) and the pooled ones worst (0.47 against 0.54 and 0.71). So
# the speed-up of ERB+EQB is its policy's, reached through its critic's targets on the expert
# rows, not its reward's.

# %% [markdown]
# SQIL (Reddy et al., 2019) is the same half-expert batches with reward 1 on the expert rows
# and 0 on the learner rows, SAC's own target and no reward learning at all
# (`results/mujoco/Hopper-v5-sqil/`, the headline's settings, 60 iterations). If ERB+EQB's
# first rise on Hopper comes through its critic's targets on the expert rows, SQIL, which has
# only those, should rise as fast. The cell puts each SQIL seed beside the headline's ERB+EQB
# run of the same seed: its first iteration at 90% of the expert, the share of the iterations
# from then on still at 90% or more ("stays"), and its mean return over iterations 11-60,
# after the first rise.

# %%
from mujoco_exp.report import stays_fraction
from mujoco_exp.results import first_reach, load_groups

sqil_rows = {}
with contextlib.chdir(ROOT):
    beside = [g for g in load_groups([str(shipped / "Hopper-v5-fixed")]) if g.bootstrap != "erb"]
    sqil_groups = load_groups([str(shipped / "Hopper-v5-sqil")])
sqil_seeds = sqil_groups[0].seeds if sqil_groups else []
for g in sqil_groups + beside:
    for seed, curve in zip(g.seeds, g.det, strict=True):
        if seed in sqil_seeds:
            first = first_reach(curve, 0.9 * g.expert)
            stays = stays_fraction(curve, 0.9 * g.expert)
            sqil_rows[g.bootstrap, seed] = (first, stays, curve[10:].mean() / g.expert)
            print(
                f"{g.method:22s} seed {seed}: first at 90% "
                + ("never" if np.isnan(first) else f"{first:.0f}")
                + ", stays "
                + ("-" if np.isnan(stays) else f"{stays:.0%}")
                + f", mean over iterations 11-{curve.size}: {curve[10:].mean() / g.expert:.0%}"
            )
if not sqil_rows:
    print("No SQIL run is committed yet (results/mujoco/Hopper-v5-sqil/queue.txt).")

# %% [markdown]
# What it says (seeds 0 and 1, the two SQIL seeds committed so far): SQIL, with its reward fixed
# at 1 and 0, reaches 90% of the expert at iterations 2 and 3, as soon as ERB+EQB (5 and 3), so
# on Hopper the first rise needs no learned reward at all. What SQIL lacks is coming back: from
# iteration 9 (seed 0) and 8 (seed 1) it stands at about 1000, a third of the expert, where
# MaxEntIRL stands (their means over iterations 11-60: 31% and 30% against MaxEntIRL's 30% and
# 34%), and is at 90% in only 3% and 5% of its iterations from the first one at 90%. ERB+EQB on
# the same seeds is there in 46% and 55% of them, and averages 51% and 67% over iterations
# 11-60. So what ERB+EQB has beyond SQIL, its learned reward or the expert's next action a'_E
# in its target, is what brings it back. These runs cannot tell which; the first stability
# study's `frozen-reward` run (ERB+EQB with r(s) never updated; 20 iterations) comes back too
# (at 90% in 33% and 33% of its iterations), which points at a'_E. Two seeds prove little;
# SQIL's seeds 2-4 are queued.

# %% [markdown]
# ## A short live run
#
# InvertedDoublePendulum-v5 is the cheapest task with a shipped expert. Below, MaxEntIRL without
# and with ERB+EQB, each for a few iterations of `LIVE_SAC_STEPS` SAC steps (the paper uses 5000
# steps per iteration; here an iteration is shorter, to keep the notebook short). It is there to
# show the loop running and its diagnostics, not to learn the task: the cell prints how close to
# the expert's return each run gets. For a lecture break, set `LIVE_ITERATIONS = 20`; the cell
# prints how long that would take, from its own time per iteration.

# %%
import time

from mujoco_exp.config import IRLConfig
from mujoco_exp.irl import run_irl

LIVE_ENV = "InvertedDoublePendulum-v5"
LIVE_ITERATIONS = course.sized(3, 1)
LIVE_SAC_STEPS = course.sized(1000, 200)
live_dir = Path(tempfile.mkdtemp(prefix="mujoco-live-"))
live_rows = {}
if LIVE_ENV in experts:
    start = time.perf_counter()
    for bootstrap in ("none", "erb+eqb"):
        config = IRLConfig(
            env=LIVE_ENV,
            demos=str(experts[LIVE_ENV]),
            bootstrap=bootstrap,
            seed=0,
            iterations=LIVE_ITERATIONS,
            sac_steps=LIVE_SAC_STEPS,
            random_steps=course.sized(1000, 100),
            learner_episodes=course.sized(2, 1),
            horizon=course.sized(1000, 100),
            eval_episodes=course.sized(2, 1),
            device="cpu",
            out=str(live_dir / bootstrap),
        )
        live_rows[bootstrap] = run_irl(config, progress=True).rows()
    per_iteration = (time.perf_counter() - start) / (2 * LIVE_ITERATIONS)
    for bootstrap, rows in live_rows.items():
        for row in rows:
            print(
                f"{bootstrap:8s} iteration {row['iteration']}: env steps {row['env_steps']}, "
                f"deterministic return {float(row['det_return_mean']):8.1f}"
            )
        best = max(float(row["det_return_mean"]) for row in rows)
        share = best / expert_level[LIVE_ENV]
        print(f"{bootstrap:8s} best: {share:.0%} of the demonstrations' return")
    print(
        f"the live runs took {2 * LIVE_ITERATIONS * per_iteration:.0f} s, "
        f"{per_iteration:.0f} s per iteration: LIVE_ITERATIONS = 20 would take about "
        f"{2 * 20 * per_iteration / 60:.0f} minutes (both runs, at {LIVE_SAC_STEPS} SAC steps)"
    )
else:
    print(f"No {LIVE_ENV} expert is shipped (experts/{LIVE_ENV}/demos.npz): live run skipped.")

# %% [markdown]
# The same report as for the shipped runs, on the live ones (its x-axis says 5000 steps per
# iteration; here each iteration is `LIVE_SAC_STEPS` steps):

# %%
if live_rows:
    with contextlib.chdir(ROOT):
        text = report([str(live_dir)], str(live_dir / "report"))
    display(Markdown("\n".join(ln for ln in text.splitlines() if not ln.startswith("figure: "))))
    for figure in sorted((live_dir / "report").glob("*.png")):
        display(Image(filename=str(figure)))

# %% [markdown]
# ## Try this
#
# Each item has a hint and a worked solution; open them after you have tried. These items train
# SAC on MuJoCo, which takes minutes, so the solutions were not run for you: they say what the
# committed runs under `results/mujoco/` show (and which file holds it) and what to look for in
# your own run, which has one seed and short iterations.
#
# 1. Run the live cell with `LIVE_ITERATIONS = 20` during a break. After how many iterations
#    does ERB+EQB pass half of the expert's return, and MaxEntIRL?
#
#    <details><summary>Hint</summary>
#
#    Compare environment steps (the `env steps` the cell prints), not iterations: a live
#    iteration is `LIVE_SAC_STEPS = 1000` SAC steps, a committed run's iteration 5000. Half of
#    the shipped expert's deterministic return is printed in the expert cell (its
#    `deterministic return` divided by 2).
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    Set `LIVE_ITERATIONS = 20` in the live cell and run it and the report cell after it; the
#    report's "Iterations to 50%" table answers the question for your run. The closest committed run
#    is `results/mujoco/InvertedDoublePendulum-v5-smoke/` (its `README.md` and `report/report.md`):
#    the same task and expert (deterministic return 9359.6), MaxEntIRL, seed 0, six iterations of
#    5000 steps each. There ERB+EQB passed half of the expert's return at iteration 2 (10,000 steps)
#    and 90% at iteration 3, then fell back and climbed again (3765, 7497, 7498); MaxEntIRL stayed
#    at 33-39 and did not pass half in six iterations (30,000 steps). Your 20 short iterations are
#    20,000 steps, so expect MaxEntIRL not to get there either, and ERB+EQB to pass half at some
#    point, maybe not for good: one seed can pass a level and fall back.
#
#    </details>
#
# 2. Add `"erb"` to the bootstraps of the live run: is the gain from ERB or from EQB here?
#
#    <details><summary>Hint</summary>
#
#    Change the loop to `for bootstrap in ("none", "erb", "erb+eqb"):`; the report cell then
#    has a row for each. The committed Hopper runs have all three, and the Hopper stability
#    study has ERB on the current code.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    for bootstrap in ("none", "erb", "erb+eqb"):
#        ...  # the body of the live cell's loop, unchanged
#    ```
#
#    (the rest of the live cell unchanged; it runs half as long again). On Hopper the committed
#    runs say the gain is EQB's. In `results/mujoco/Hopper-v5-fixed/report/report.md` (60
#    iterations, 5 seeds of each method) only ERB+EQB reaches half of the expert's return on
#    every seed (iterations 4, 2, 4, 4 and 4); MaxEntIRL gets there on three seeds of five (at
#    41, 54 and 18), ERB on three of five (at 30, 23 and 13), and only ERB+EQB reaches 90% (5, 3,
#    4, 8, 6). Over the last 5 iterations MaxEntIRL is at 55% of the expert, ERB at 61% and
#    ERB+EQB at 75%. In
#    the stability study (`results/mujoco/Hopper-v5-eqb-stability/README.md`), ERB
#    (`no-next-action`, ERB bit for bit) never reaches 90% in 20 iterations on either seed and
#    ends at 22% of the expert, against 59% for the paper's EQB. No ERB-only run on
#    InvertedDoublePendulum is committed: your live run is the first answer for this task, with
#    one seed.
#
#    </details>
#
# 3. The paper raises EQB's entropy weight on expert rows to $\alpha_E = 1$ (Appendix B) while
#    SAC keeps $\alpha = 0.2$. Set `alpha_expert=0.2` in `IRLConfig` and compare.
#
#    <details><summary>Hint</summary>
#
#    Run ERB+EQB twice, with `alpha_expert=1.0` and `0.2`, into different folders, so the
#    report shows both (it names the second `maxentirl/erb+eqb [alpha_E=0.2]`). What does α_E do
#    to the soft maximum's bonus (notebook 3)?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    In the live cell, replace the loop header and the two lines that use `bootstrap`:
#
#    ```python
#    for bootstrap, alpha_e in [("none", 1.0), ("erb+eqb", 1.0), ("erb+eqb", 0.2)]:
#        name = f"{bootstrap} alpha_E={alpha_e:g}"
#        config = IRLConfig(
#            env=LIVE_ENV,
#            demos=str(experts[LIVE_ENV]),
#            bootstrap=bootstrap,
#            alpha_expert=alpha_e,
#            seed=0,
#            iterations=LIVE_ITERATIONS,
#            sac_steps=LIVE_SAC_STEPS,
#            random_steps=course.sized(1000, 100),
#            learner_episodes=course.sized(2, 1),
#            horizon=course.sized(1000, 100),
#            eval_episodes=course.sized(2, 1),
#            device="cpu",
#            out=str(live_dir / name.replace(" ", "_")),
#        )
#        live_rows[name] = run_irl(config, progress=True).rows()
#    ```
#
#    On Hopper the committed study (`results/mujoco/Hopper-v5-eqb-stability/README.md`,
#    variant `alpha-expert-0.2`, 2 seeds × 20 iterations) answers it: with α_E = 0.2 EQB is no
#    faster than ERB. Neither seed reaches 90% of the expert's return, and the last 5
#    iterations are at 20% of the expert (ERB: 22%), against the paper's α_E = 1, which reaches
#    90% at iterations 5 and 3 and is at 59% over its last 5 iterations. The soft maximum's
#    bonus is at most α_E log 2: 0.69 per step at α_E = 1, only 0.14 at 0.2. No committed
#    InvertedDoublePendulum run has `alpha_expert=0.2`, so your live run is new data, one seed.
#
#    </details>
#
# 4. From a terminal: `python -m mujoco_exp irl -h` lists every knob of the run, with f-IRL's
#    defaults.
#
#    <details><summary>Hint</summary>
#
#    Run it from the repository root with the virtual environment active. Find the options of
#    the two recipes, the one that picks f-IRL's objective, and the ones that set how long an
#    iteration is.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    Every option is a field of `IRLConfig` with dashes for underscores (`--alpha-expert` is
#    `alpha_expert`), so whatever the notebook sets, the command line can too. The recipes:
#    `--bootstrap {none,erb,erb+eqb}` (default `none`), `--expert-fraction` (0.5),
#    `--alpha-expert` (1.0), `--eqb-value` (the paper's `soft-max` and the ablations of
#    notebook 3) and `--eqb-without-next-action` (the plumbing check). The loop:
#    `--objective {maxentirl,fkl,rkl,js}`, `--iterations` (200), `--sac-steps` (5000 per
#    iteration), `--learner-episodes` (10), `--expert-episodes` (4) and `--horizon` (1000).
#    SAC: `--alpha` (0.2), `--auto-alpha`, `--lr` (0.001), `--batch-size` (100), `--gamma`
#    (0.99), `--tau` (0.005). The reward: `--reward-net`, `--reward-lr` (0.0001),
#    `--reward-clamp` (10) and `--freeze-reward`. A run from the terminal, for example:
#
#    ```bash
#    python -m mujoco_exp irl --env InvertedDoublePendulum-v5 \
#        --demos experts/InvertedDoublePendulum-v5/demos.npz --bootstrap erb+eqb \
#        --iterations 6 --out runs/idp
#    ```
#
#    </details>
