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
# # 7. The paper, reproduced
#
# **Learning objectives.** After this notebook you can
# - find each figure and table of the paper that this repository reproduces, beside the paper's
#   own numbers where it gives them;
# - read the toy claims' PASS or FAIL verdicts and the metric behind each;
# - rerun any of these results, knowing its command line and its cost first.
#
# **Prerequisites.** Notebooks 1 to 6, or the book's glossary for their terms.

# %% [markdown]
# This chapter puts every figure and table of the paper that this repository reproduces in one
# place: the toy grid of Section 6, the shaky-hands figure of Section 4.1, the paper's claims
# about the toy, and the MuJoCo results of Section 7 with the stability study that follows them
# up. Where the repository quotes the paper's own numbers (README.md's Hopper table), they
# stand next to ours, and the sentence that compares the two is computed, not written.
#
# Each section has two kinds of code cell:
#
# - a **fast path** that draws from the committed results under `results/`, in seconds;
# - a **recompute** cell that reruns the experiment, guarded by `RECOMPUTE` (the toy) or
#   `RECOMPUTE_MUJOCO` (the MuJoCo runs) in the next cell.
#   It first shows the command line that does the same from a terminal and what it costs: the
#   cost the repository documents (quoted from the file that documents it, with the file's
#   name), the cost the committed runs recorded themselves, and, once it has run, the time the
#   cell took, measured on whatever else the machine was doing.
#
# With `COURSE_SMOKE=1` (the tests and the book's build) the recompute cells run at the
# package's smoke size, so that the code path is checked; their numbers then mean nothing.

# %%
from toytree import course, reproduction

SMOKE = course.smoke_mode()
RECOMPUTE = False  # True: rerun the toy experiments at full size (minutes)
RECOMPUTE_MUJOCO = False  # True: rerun the committed MuJoCo runs at full size (core-hours)
# In smoke mode every recompute cell runs, at the smoke size.
RERUN, RERUN_MUJOCO = RECOMPUTE or SMOKE, RECOMPUTE_MUJOCO or SMOKE
ROOT = course.repo_root()
TOY_DIR = ROOT / "results" / "toytree"
MUJOCO_DIR = ROOT / "results" / "mujoco"
recomputed = {}  # what the recompute cells ran, for whoever checks this notebook
print(
    "smoke mode" if SMOKE else "full size",
    f"| recompute the toy: {RERUN}, the MuJoCo runs: {RERUN_MUJOCO}",
)

# %% [markdown]
# ## 1. The tree grid: branching factor against the policy's learning rate
#
# Section 6 trains MaxEntIRL, ERB and ERB+EQB on the tree MDP over a grid of branching factors
# $b$ and policy learning rates $\eta_\pi$. `python -m toytree figures` writes every curve
# of this grid, and of the shaky-hands figure, to one tidy file, `results/toytree/curves.csv`
# (a row per experiment, configuration, seed and iteration; the return is the true return of
# the learner's policy). The cell reads it and draws the figure with
# `toytree.plots.tree_figure`, the function that drew the committed `tree_mdp.png`.

# %%
import tempfile
import time
from pathlib import Path

import numpy as np
from IPython.display import Image, Markdown, display

from toytree import plots
from toytree.experiments import read_curves

start = time.perf_counter()
committed = read_curves(str(TOY_DIR / "curves.csv"))
tree = np.array(committed.experiment) == "tree"
branchings = sorted(set(committed.branching[tree].tolist()))
policy_lrs = sorted(set(committed.policy_lr[tree].tolist()), reverse=True)
expert = float(committed.depth[0])  # the demonstration's return is the tree's depth
budget = committed.returns.shape[1] - 1
print(
    f"curves.csv: {len(committed.seed)} curves ({int(tree.sum())} on the tree grid, "
    f"{int((~tree).sum())} under shaky hands),\n{budget} iterations, "
    f"{len(set(committed.seed.tolist()))} seeds, expert return {expert:g}; "
    f"b in {branchings}, eta_pi in {policy_lrs}"
)
figure_dir = Path(tempfile.mkdtemp(prefix="paper-reproduced-"))
plots.tree_figure(committed, branchings, policy_lrs, expert, str(figure_dir / "tree_mdp.png"))
display(Image(filename=str(figure_dir / "tree_mdp.png")))
print(f"read and drawn in {time.perf_counter() - start:.1f} s")

# %% [markdown]
# The numbers behind the figure, as the claims report measures them (`toytree.claims`, per
# seed, gathered by `toytree.reproduction.tree_grid`): **T90**, the first iteration at 90% of
# the expert's return (the paper's table metric; "> budget" when a seed never gets there), and
# **AUC**, the area under the curve as a share of the expert's return. The paper's Section 6
# says that ERB accelerates learning over MaxEntIRL and that EQB "significantly accelerates
# learning" when the policy cannot keep up with its critic, its effect diminishing when it
# can; the sentences under the table check the order that implies, ERB+EQB at or above ERB and
# ERB above MaxEntIRL, on our curves.

# %%
from toytree.claims import MUCH_FASTER

grid = reproduction.tree_grid(committed)
display(Markdown(reproduction.tree_grid_table(grid, budget, plots.LABELS)))
paper_order = ["erb+eqb", "erb", "maxentirl"]
by_auc = {k: sorted(cell, key=lambda m: -cell[m]["auc"].mean()) for k, cell in grid.items()}
in_order = [k for k, order in by_auc.items() if order == paper_order]
out_of_order = [f"b = {b}, eta_pi {lr:g}" for b, lr in grid if (b, lr) not in in_order]
sentences = [
    f"The paper: ERB+EQB at or above ERB, ERB above MaxEntIRL. This toy, by AUC: that order at "
    f"{len(in_order)} of {len(grid)} grid points"
    + (f" (not at {', '.join(out_of_order)})." if out_of_order else ".")
]
slowest = min(policy_lrs)
for b in branchings:
    gaps = {
        lr: grid[(b, lr)]["erb+eqb"]["auc"].mean() - grid[(b, lr)]["erb"]["auc"].mean()
        for lr in policy_lrs
    }
    widest = max(gaps, key=gaps.get)
    ratio = grid[(b, slowest)]["erb"]["t90"].mean() / grid[(b, slowest)]["erb+eqb"]["t90"].mean()
    sentences.append(
        f"At b = {b}, EQB's AUC lead over ERB is widest at eta_pi {widest:g} "
        f"({gaps[widest]:+.3f}); at eta_pi {slowest:g} ERB+EQB reaches 90% {ratio:.2f}x sooner "
        "than ERB, "
        + ("at least" if ratio >= MUCH_FASTER else "less than")
        + f" the {MUCH_FASTER:g}x the claims report asks of 'much faster'."
    )
display(Markdown("\n\n".join(sentences)))

# %% [markdown]
# **Recompute.** The same grid from scratch with the package's `run_experiments` (the tree
# experiment of `python -m toytree figures`), drawn by the same function. At full size the
# learner is deterministic for a seed, so the cell also prints how far the new curves are
# from the committed ones (curves.csv rounds the returns it writes).

# %%
from toytree import ToyConfig, expert_return
from toytree.cli import SMOKE as TOY_SMOKE
from toytree.experiments import run_experiments

TOY = course.sized(ToyConfig(), ToyConfig().with_(**TOY_SMOKE))
WORKERS = course.sized(2, 1)
FIGURES = f"python -m toytree figures{' --smoke' if SMOKE else ''} --workers {WORKERS} --out DIR"
FIGURES_COST = reproduction.documented(
    ROOT / "results" / "README.md", "the full `figures` run takes"
)
display(
    Markdown(
        reproduction.recompute_note(
            [f"{FIGURES}   # the tree grid and shaky hands; this cell runs the grid"],
            [("results/README.md, for both experiments", FIGURES_COST)],
        )
    )
)
tree_rerun = None
if RERUN:
    start = time.perf_counter()
    tree_rerun = run_experiments(
        TOY, range(TOY.seeds), WORKERS, experiments=("tree",), progress=False
    )
    path = figure_dir / "tree_mdp_rerun.png"
    plots.tree_figure(
        tree_rerun, TOY.grid_branchings, TOY.grid_policy_lrs, expert_return(TOY), path
    )
    display(Image(filename=str(path)))
    print(
        f"recomputed in {time.perf_counter() - start:.1f} s wall, {'smoke' if SMOKE else 'full'} "
        f"size ({TOY.iterations} iterations, {TOY.seeds} seeds), {WORKERS} worker(s)"
    )
    recomputed["tree"] = len(tree_rerun.seed)
    if not SMOKE:
        difference = reproduction.curves_difference(tree_rerun, committed)
        print(f"largest difference from the committed curves.csv: {difference:.1e}")
else:
    print("RECOMPUTE is False: nothing rerun; the figure above is the committed curves.csv.")

# %% [markdown]
# ## 2. Shaky hands: behaviour cloning against dynamics-aware IRL
#
# Section 4.1: the learner's hands are shaky (with some probability its action is replaced by
# a random one) and an extra action climbs back to the parent, so a learner knocked off the
# path can recover; the expert's demonstration stays clean. The paper's text says: "BC suffers
# from covariate shift, as it is unable to recover after stochastic perturbations have led it
# to off-expert-distribution states, while dynamics-aware ERB is able to recover to the expert
# path and converge to higher returns"; the claims report checks it as claim (d), BC
# plateauing below ERB and ERB+EQB. The curves are the `shaky` experiment of the same
# curves.csv, drawn with `toytree.plots.shaky_figure` (the committed `shaky_hands.png`); the
# plateau is claim (d)'s, `toytree.claims.plateau`. Notebook 4 explains the experiment with a
# slider, and measures how far the IRL learners' policies do recover to the path.

# %%
from toytree.claims import PLATEAU_FRACTION, plateau
from toytree.experiments import SHAKY_METHODS

shaky_p = float(committed.shaky[~tree][0])
shaky_lr = float(committed.policy_lr[~tree][0])
plots.shaky_figure(committed, shaky_p, shaky_lr, expert, str(figure_dir / "shaky_hands.png"))
display(Image(filename=str(figure_dir / "shaky_hands.png")))
plateaus = {m: plateau(committed.select(experiment="shaky", method=m)) for m in SHAKY_METHODS}
header = ["method", f"plateau (mean of the last {PLATEAU_FRACTION:.0%} of iterations)", "seeds"]
rows = [[plots.LABELS[m], f"{v.mean():.2f} +- {v.std():.2f}", len(v)] for m, v in plateaus.items()]
display(Markdown(reproduction.markdown_table(header, rows)))
bc_below = all(plateaus["bc"].max() < plateaus[m].min() for m in ("erb", "erb+eqb"))
display(
    Markdown(
        f"The paper: BC plateaus below ERB and ERB+EQB. This toy (shaky {shaky_p:g}, eta_pi "
        f"{shaky_lr:g}): BC {plateaus['bc'].mean():.2f} against ERB "
        f"{plateaus['erb'].mean():.2f} and ERB+EQB {plateaus['erb+eqb'].mean():.2f}: "
        + (
            "BC is below both on every seed, as in the paper, with the absorbing leaf this "
            "figure uses (the next cell shows what a leaf that ends the episode does)."
            if bc_below
            else "not below both."
        )
    )
)

# %% [markdown]
# The paper does not say whether a leaf ends a shaky-hands episode. The figure uses an
# absorbing leaf (`ToyConfig.absorbing_leaf`, the fixed-horizon convention of f-IRL, which the
# paper keeps for MuJoCo). `diagnostics/shaky_hands.py` measured what a leaf that ends the
# episode does instead, on one seed; its output is committed as
# `results/toytree/shaky_hands_diagnosis.txt` (`results/README.md` explains the mechanism).
# The table puts its returns beside the figure's plateaus.

# %%
diagnosis_text = (TOY_DIR / "shaky_hands_diagnosis.txt").read_text()
diagnosis_settings, diagnosis_returns = reproduction.parse_diagnosis(diagnosis_text)
checkpoints = sorted({it for v in diagnosis_returns.values() for it in v})
print("diagnosis:", diagnosis_settings)
header = [
    "method",
    *(f"terminal leaf, seed 0: return at iteration {it}" for it in checkpoints),
    "absorbing leaf (the figure): plateau, mean over seeds",
]
rows = [
    [plots.LABELS[m], *(f"{diagnosis_returns[m][it]:.2f}" for it in checkpoints)]
    + [f"{plateaus[m].mean():.2f}"]
    for m in SHAKY_METHODS
    if m in diagnosis_returns
]
display(Markdown(reproduction.markdown_table(header, rows)))
last = checkpoints[-1]
leads = {
    m: (
        diagnosis_returns[m][last] - diagnosis_returns["bc"][last],
        plateaus[m].mean() - plateaus["bc"].mean(),
    )
    for m in ("erb", "erb+eqb")
}
sensitivity = (TOY_DIR / "sensitivity.txt").read_text().splitlines()
terminal_row = next(line for line in sensitivity if "a leaf ends the episode" in line)
terminal_d = terminal_row.split()[-1]  # the last column is claim (d)
display(
    Markdown(
        "Lead over BC with a terminal leaf (iteration "
        f"{last}, seed 0) and with the absorbing leaf (plateau): "
        + "; ".join(f"{plots.LABELS[m]} {a:+.2f} and {b:+.2f}" for m, (a, b) in leads.items())
        + ". Claim (d) (every BC seed below every ERB and every ERB+EQB seed) with a leaf "
        f"that ends the episode, all seeds (`sensitivity.txt`): {terminal_d}. So the claim "
        + (
            "holds here because of the absorbing leaf."
            if terminal_d == "FAIL"
            else "holds here with either leaf."
        )
    )
)

# %% [markdown]
# **Recompute.** The shaky-hands experiment of `python -m toytree figures`, and at full size
# the diagnosis script, whose output the cell compares with the committed file (the script has
# no smoke size, so smoke mode leaves it out).

# %%
import contextlib
import io
import runpy

DIAGNOSIS = ROOT / "diagnostics" / "shaky_hands.py"
display(
    Markdown(
        reproduction.recompute_note(
            [
                f"{FIGURES}   # this cell runs its shaky-hands experiment",
                "python diagnostics/shaky_hands.py",
            ],
            [
                ("results/README.md, for both experiments of figures", FIGURES_COST),
                (
                    "diagnostics/shaky_hands.py",
                    reproduction.documented(DIAGNOSIS, "Usage: python diagnostics/shaky_hands.py"),
                ),
            ],
        )
    )
)
shaky_rerun = None
if RERUN:
    start = time.perf_counter()
    shaky_rerun = run_experiments(
        TOY, range(TOY.seeds), WORKERS, experiments=("shaky",), progress=False
    )
    path = figure_dir / "shaky_hands_rerun.png"
    plots.shaky_figure(
        shaky_rerun, TOY.shaky_probability, TOY.shaky_policy_lr, expert_return(TOY), path
    )
    display(Image(filename=str(path)))
    rerun_plateaus = {
        m: plateau(shaky_rerun.select(experiment="shaky", method=m)) for m in SHAKY_METHODS
    }
    print("plateaus: " + ", ".join(f"{m} {v.mean():.2f}" for m, v in rerun_plateaus.items()))
    print(f"recomputed in {time.perf_counter() - start:.1f} s wall")
    recomputed["shaky"] = len(shaky_rerun.seed)
    if SMOKE:
        print("smoke mode: the diagnosis script has no smoke size; not rerun")
    else:
        difference = reproduction.curves_difference(shaky_rerun, committed)
        print(f"largest difference from the committed curves.csv: {difference:.1e}")
        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()) as output:
            runpy.run_path(str(DIAGNOSIS), run_name="__main__")
        same = output.getvalue().strip() == diagnosis_text.strip()
        print(
            f"diagnosis rerun in {time.perf_counter() - start:.1f} s: "
            + ("the same text as" if same else "differs from")
            + " the committed shaky_hands_diagnosis.txt"
        )
else:
    print("RECOMPUTE is False: nothing rerun.")

# %% [markdown]
# ## 3. The paper's claims about the toy, PASS or FAIL
#
# `python -m toytree claims` checks the paper's claims about the toy on curves.csv, each by a
# rule fixed in `toytree/claims.py` before looking at the numbers, and writes
# `results/toytree/claims.txt`. The table is that file, parsed
# (`toytree.reproduction.parse_claims`); "the paper's claim" is the claim as the report words
# it. The cell then recomputes the report from the committed curves.csv, to show that the file
# is what the curves say.

# %%
from toytree.claims import claims_report

claims_text = (TOY_DIR / "claims.txt").read_text()
claims_file = reproduction.parse_claims(claims_text)
print(claims_file.header)
header = ["claim", "the paper's claim", "rule", "measured", "verdict"]
rows = [
    [f"({c.key})", c.statement, c.rule, "<br>".join(c.measured), "PASS" if c.passed else "FAIL"]
    for c in claims_file.claims
]
display(Markdown(reproduction.markdown_table(header, rows)))
failed = [f"({c.key})" for c in claims_file.claims if not c.passed]
start = time.perf_counter()
claims_consistent = claims_report(committed, claims_file.source) == claims_text.strip("\n")
display(
    Markdown(
        f"The paper makes these {claims_file.total} claims about the toy; this toy's curves "
        f"support {claims_file.passed} of them by the rules above"
        + (f", and {', '.join(failed)} FAIL." if failed else ".")
        + " claims.txt recomputed from the committed curves.csv is "
        + ("the same text" if claims_consistent else "**a different text**")
        + f" ({time.perf_counter() - start:.1f} s)."
    )
)

# %% [markdown]
# **Recompute.** The claims on the curves the two recompute cells above produced (at smoke
# size the claims are checked on tiny runs, and fail).

# %%
display(
    Markdown(
        reproduction.recompute_note(
            ["python -m toytree claims --from DIR   # DIR: where figures wrote curves.csv"],
            [("measured", "the time this cell prints: the claims take seconds")],
        )
    )
)
if RERUN:
    from toytree.experiments import merge

    start = time.perf_counter()
    rerun_claims = reproduction.parse_claims(
        claims_report(merge(tree_rerun, shaky_rerun), "the curves recomputed above")
    )
    header = ["claim", "committed", "recomputed"]
    rows = [
        [f"({a.key})", "PASS" if a.passed else "FAIL", "PASS" if b.passed else "FAIL"]
        for a, b in zip(claims_file.claims, rerun_claims.claims, strict=True)
    ]
    display(Markdown(reproduction.markdown_table(header, rows)))
    print(
        f"recomputed: {rerun_claims.passed} of {rerun_claims.total} PASS, in "
        f"{time.perf_counter() - start:.1f} s"
    )
    recomputed["claims"] = rerun_claims.total
else:
    print("RECOMPUTE is False: nothing rerun.")

# %% [markdown]
# ## 4. MuJoCo: the Hopper table and curves
#
# Section 7 counts (Tables 3, 1 and 4, at 50, 70 and 90%), for MaxEntIRL alone, with ERB and
# with ERB+EQB, the iterations until the **deterministic return** (the true return of the
# policy playing its mean action, $\tanh \mu(s)$, with no sampling noise, over the evaluation
# episodes; averaged over seeds) reaches each level (`mujoco_exp.results.LEVELS`) of the
# expert's return, which is the demonstrations' average return (Table 2, "Average
# Demonstration Performance"); ours is too, with the expert's return in a fresh deterministic
# evaluation printed beside it.
# `results/mujoco/Hopper-v5-fixed/` holds our runs, on the current code (60 iterations of each
# method, seeds 0-4; a run still going is named and left out; its README says how they ran, and
# `results/mujoco/Hopper-v5-mlp-reward/` keeps the earlier runs that predate two fixes). The paper's
# numbers are its tables as `mujoco_exp.results` holds them (README.md quotes the same), read
# by `results.paper_iterations`; the paper ran Hopper-v2 with its own expert. The runs are read
# and counted by `mujoco_exp.results` (`load_groups`, `level_firsts`), tabulated by
# `mujoco_exp.headline` (`headline_table`, the README's table for these runs) and
# `mujoco_exp.report` (`final_table`), and drawn by `mujoco_exp.figures` (`plot`); notebook 6
# shows the full report of every study.

# %%
from mujoco_exp import figures, headline, results, studies, variant_figures
from mujoco_exp import report as mj

HOPPER = MUJOCO_DIR / "Hopper-v5-fixed"
with contextlib.chdir(ROOT):  # run configs name their demonstrations from the root
    hopper = results.load_groups([str(HOPPER)])
paper = results.paper_iterations(hopper[0].env)  # (first iteration, iterations run)
ours = {g.bootstrap: results.level_firsts(g) for g in hopper}
task = results.task_of(hopper[0].env)
print(
    f"expert (the demonstrations' return): ours {hopper[0].expert:.1f} (fresh deterministic "
    f"evaluation {hopper[0].expert_evaluated:.1f}), the paper's "
    f"{results.PAPER_EXPERT[task]:.1f} ({task}-v2)"
)
for g in hopper:
    print(f"{g.method}: {len(g.seeds)} seeds x {g.det.shape[1]} iterations")
display(Markdown("\n".join(headline.headline_table(hopper))))

# %% [markdown]
# The table is README.md's headline table for these runs. In each "ours" column the first
# number is the first iteration at which the *mean curve* (the mean over seeds at each
# iteration) reaches the level; the seeds in brackets are each seed's own first iteration. A
# mean curve can cross later than every one of its seeds: when the seeds cross at different
# iterations and dip below again after, the mean is at the level only once enough of them are
# high at the same iteration. The cell prints, for each method and level where that
# happens, every seed's return (as a share of the expert's) from the first seed's crossing to
# the mean's.

# %%
for g in hopper:
    for level in results.LEVELS:
        late = mj.mean_after_seeds(g, level)
        if late is None:
            continue
        firsts, mean_first, shares = late
        print(
            f"{headline.method_label(g)}, {level:.0%}: seeds first at "
            + ", ".join(f"{f:.0f}" for f in firsts)
            + f", the mean curve at {mean_first:.0f}"
        )
        for it, seeds in enumerate(shares, start=int(min(firsts))):
            print(
                f"  iteration {it:2d}: seeds "
                + ", ".join(f"{v:4.0%}" for v in seeds)
                + f"; mean {seeds.mean():4.0%}"
                + ("  <- the mean reaches the level" if seeds.mean() >= level else "")
            )

# %% [markdown]
# The paper against our runs, level by level (`mujoco_exp.headline.paper_order`): ERB+EQB's
# speed-up over MaxEntIRL (`mujoco_exp.report.speedup`, "> x" where the baseline never got
# there), and for each pair of methods whether the first is ahead (fewer iterations,
# `mujoco_exp.results.ahead_of`). "Cannot tell" means both runs stopped before the level, so
# our runs do not order them; `headline.agreement` counts the pairs.

# %%
verdict = {True: "ahead", False: "behind", None: "cannot tell"}
NAMES = {"none": "MaxEntIRL", "erb": "ERB", "erb+eqb": "ERB+EQB"}
orders = headline.paper_order(hopper)
counts = headline.agreement(orders)
lines = [
    f"- **{o.level:.0%}**: ERB+EQB over MaxEntIRL, paper {o.paper_speedup}, ours "
    f"{o.our_speedup}; "
    + "; ".join(
        f"{NAMES[a]} vs {NAMES[b]}: paper {verdict[on_paper]}, ours {verdict[on_ours]}"
        for (a, b), (on_paper, on_ours) in o.pairs.items()
    )
    for o in orders
]
lines.append(
    f"\nOf {sum(counts.values())} comparisons, ours agree with the paper's order in "
    f"{counts['agree']}, disagree in {counts['disagree']}, and cannot tell in "
    f"{counts['cannot tell']}."
)
display(Markdown("\n".join(lines)))

# %% [markdown]
# The curves (mean and one standard deviation over seeds, `mujoco_exp.figures.plot`), and where
# each run ends (`final_table`): the iterations-to-level table only sees the first iteration
# at a level, and a method that gets there and falls back shows here.

# %%
hopper_dir = figure_dir / "hopper"
hopper_dir.mkdir()
for figure in figures.plot(hopper, hopper_dir):
    display(Image(filename=str(figure)))
display(Markdown("\n".join(mj.final_table(hopper))))

# %% [markdown]
# **Recompute.** Every committed run again, from its own `config.json`
# (`mujoco_exp.studies.rerun_configs`; options a run predates get the value it used), by
# `mujoco_exp.sweep` in one process per core, into `runs/paper-reproduced/` (resumable: run the
# cell again and each run continues where it stopped), then the same table. The rerun runs the
# current code, so what `results/README.md` says was fixed since stays fixed. At smoke size it
# reruns one seed of each method at the tests' smallest IRL run.

# %%
import sys

from mujoco_exp.sweep import sweep


def recorded_cost(folder: Path) -> str:
    """What the committed runs under ``folder`` recorded for their iterations."""
    seconds, iterations, runs = studies.committed_seconds(folder)
    return (
        f"{runs} runs, {iterations} iterations, {seconds / 3600:.1f} core-hours, "
        f"{seconds / iterations:.0f} s per iteration"
    )


QUEUE_COST = reproduction.documented(ROOT / "queue" / "QUEUE.md", "a Hopper-v5 iteration is")
rerun_root = (
    Path(tempfile.mkdtemp(prefix="mujoco-rerun-")) if SMOKE else ROOT / "runs" / "paper-reproduced"
)
SMOKE_RUN = course.sized({}, studies.SMOKE_IRL)
hopper_tasks = studies.rerun_configs(
    HOPPER, rerun_root / HOPPER.name, ROOT, seeds=course.sized(None, {0}), **SMOKE_RUN
)
display(
    Markdown(
        reproduction.recompute_note(
            [studies.irl_command(task, ROOT) for task in hopper_tasks]
            + [f"python -m mujoco_exp report {rerun_root / HOPPER.name} --out REPORT_DIR"],
            [
                (
                    "recorded by the committed runs (metrics.csv, iteration_s)",
                    recorded_cost(HOPPER),
                ),
                ("queue/QUEUE.md", QUEUE_COST),
            ],
        )
    )
)
if RERUN_MUJOCO:
    start = time.perf_counter()
    with contextlib.redirect_stderr(sys.stdout):  # the sweep's line per finished run
        errors = sweep(hopper_tasks, jobs=WORKERS)
    with contextlib.chdir(ROOT):
        hopper_rerun = results.load_groups([str(rerun_root / HOPPER.name)])
    display(Markdown("\n".join(mj.table(hopper_rerun, max(results.LEVELS)))))
    print(
        f"{len(hopper_tasks)} runs recomputed in {time.perf_counter() - start:.1f} s wall; "
        f"failed: {errors or 'none'}"
    )
    recomputed["hopper"] = {"runs": len(hopper_tasks), "errors": errors}
else:
    print("RECOMPUTE_MUJOCO is False: nothing rerun.")

# %% [markdown]
# ## 5. After ERB+EQB gets there: the EQB stability study
#
# The paper's tables count only the first iteration at a level. On Hopper our ERB+EQB gets
# there fast and does not stay, so `results/mujoco/Hopper-v5-eqb-stability/` asks what happens
# after, and which part of EQB does what: each variant is one option of
# `python -m mujoco_exp irl` (the study's README lists them and what the study found; notebook
# 6 prints each variant's diagnostics). Below: the report's stability table
# (`mujoco_exp.report.stability_table`); two figures, the critic loss and the deterministic
# return, each with one panel per group of variants that change the same part of EQB and the
# paper's EQB in every panel as the reference (`mujoco_exp.variant_figures`; a run whose loss
# leaves the scale of the others is clipped, marked with a triangle and labelled with its
# largest value; the report's full six-panel diagnostics are
# `results/mujoco/Hopper-v5-eqb-stability/report/Hopper-v5-diagnostics.png`); and where each
# queued run stands, from the folder's contents.

# %%
STABILITY = MUJOCO_DIR / "Hopper-v5-eqb-stability"
with contextlib.chdir(ROOT):
    stability_groups = results.load_groups([str(STABILITY)])
display(Markdown("\n".join(mj.stability_table(stability_groups))))
stability_dir = figure_dir / "stability"
stability_dir.mkdir()
for figure in variant_figures.plot_variant_groups(stability_groups, stability_dir):
    display(Image(filename=str(figure)))
queue = studies.queued_runs(STABILITY / "queue.txt")
header = ["variant", "seed", "iterations queued", "iterations in metrics.csv", "status"]
rows = [[r.name, r.seed, r.iterations, r.rows, r.status] for r in queue]
display(Markdown(reproduction.markdown_table(header, rows)))

# %% [markdown]
# The paper against the study: the paper's ERB+EQB reaches the top level on Hopper-v2 at the
# iteration README.md quotes and says nothing of the iterations after it; the study's `paper`
# variant is that EQB.

# %%
top = max(results.LEVELS)
stability = mj.staying(stability_groups, top)
eqb = stability["maxentirl/erb+eqb"]  # the paper's EQB: no option changed
every = sorted(m for m, v in stability.items() if v.every_seed)
never = sorted(m for m, v in stability.items() if v.no_seed)
unfinished = [
    f"{r.name} seed {r.seed} ({r.status}, {r.rows} of {r.iterations} iterations)"
    for r in queue
    if r.status != "done"
]
display(
    Markdown(
        f"The paper: ERB+EQB first at {top:.0%} at iteration "
        f"{results.fmt_iters(*paper['erb+eqb'][top])}. Ours, the paper's EQB "
        f"({len(eqb.first)} seeds x {eqb.iterations} iterations): first at "
        + ", ".join(results.fmt_iters(f, eqb.iterations) for f in eqb.first)
        + ", then at or above the level in "
        + ", ".join("-" if np.isnan(s) else f"{s:.0%}" for s in eqb.stays)
        + " of the later iterations.\n\n"
        f"- every seed reached {top:.0%} with: {', '.join(every) or 'none'};\n"
        f"- no seed reached {top:.0%} with: {', '.join(never) or 'none'};\n"
        f"- queued and not finished: {', '.join(unfinished) or 'none'}."
    )
)

# %% [markdown]
# **Recompute.** As for the Hopper table: every committed run of the study from its own
# `config.json`. `queue/queue.sh` runs the study's `queue.txt` in two lanes (it also
# starts the queued runs that have no folder yet). At smoke size: one seed of the paper's EQB
# and of its ERB reference (`no-next-action`).

# %%
stability_tasks = studies.rerun_configs(
    STABILITY,
    rerun_root / STABILITY.name,
    ROOT,
    variants=course.sized(None, {"paper", "no-next-action"}),
    seeds=course.sized(None, {0}),
    **SMOKE_RUN,
)
display(
    Markdown(
        reproduction.recompute_note(
            ["bash queue/queue.sh results/mujoco/Hopper-v5-eqb-stability/queue.txt"]
            + ["# or one run each:"]
            + [studies.irl_command(task, ROOT) for task in stability_tasks],
            [
                (
                    "recorded by the committed runs (metrics.csv, iteration_s)",
                    recorded_cost(STABILITY),
                ),
                ("queue/QUEUE.md", QUEUE_COST),
            ],
        )
    )
)
if RERUN_MUJOCO:
    start = time.perf_counter()
    with contextlib.redirect_stderr(sys.stdout):
        errors = sweep(stability_tasks, jobs=WORKERS)
    with contextlib.chdir(ROOT):
        stability_rerun = results.load_groups([str(rerun_root / STABILITY.name)])
    display(Markdown("\n".join(mj.stability_table(stability_rerun))))
    print(
        f"{len(stability_tasks)} runs recomputed in {time.perf_counter() - start:.1f} s wall; "
        f"failed: {errors or 'none'}"
    )
    recomputed["stability"] = {"runs": len(stability_tasks), "errors": errors}
else:
    print("RECOMPUTE_MUJOCO is False: nothing rerun.")

# %% [markdown]
# ## 6. What has not run yet
#
# Every study folder under `results/mujoco/`, from its contents: the run folders that hold at
# least one finished iteration, and the runs its `queue.txt` lists (`queue/QUEUE.md`
# gives the order of the queues and what each is for). A study whose queue has not started is
# "not run yet"; the cost of the queued iterations is estimated at the per-iteration cost the
# committed Hopper runs recorded.

# %%
all_studies = studies.study_status(MUJOCO_DIR)
hopper_seconds, hopper_iterations, _ = studies.committed_seconds(HOPPER)
rows = studies.status_rows(all_studies, hopper_seconds / hopper_iterations)
header = ["study", "runs with results", "queued runs", "not run yet", "iterations to go"]
header += ["core-hours to go (at Hopper's cost)", "status"]
display(Markdown(reproduction.markdown_table(header, rows)))
not_run_studies = studies.studies_not_run(all_studies)
print(f"Not run yet: {', '.join(not_run_studies) or 'none'}.")

# %% [markdown]
# ## Summary: the paper against this repository
#
# One line per section, every cell computed above.

# %%
paper_top, ours_top = orders[-1].pairs[("erb+eqb", "none")]  # at the top level
stays = ", ".join("-" if np.isnan(s) else f"{s:.0%}" for s in eqb.stays)
summary = [
    [
        "tree grid",
        "ERB+EQB >= ERB > MaxEntIRL",
        f"that order by AUC at {len(in_order)} of {len(grid)} grid points",
        "yes" if len(in_order) == len(grid) else "partly",
    ],
    [
        "toy claims",
        f"{claims_file.total} claims",
        f"{claims_file.passed} PASS" + (f", {', '.join(failed)} FAIL" if failed else ""),
        "yes" if not failed else "partly",
    ],
    [
        "shaky hands",
        "BC plateaus below ERB and ERB+EQB",
        f"BC {plateaus['bc'].mean():.2f}, ERB {plateaus['erb'].mean():.2f}, "
        f"ERB+EQB {plateaus['erb+eqb'].mean():.2f} with the absorbing leaf; claim (d) with a "
        f"terminal leaf: {terminal_d}",
        ("yes, because of the absorbing leaf" if terminal_d == "FAIL" else "yes")
        if bc_below
        else "no",
    ],
    [
        "Hopper table",
        f"ERB+EQB {verdict[paper_top]} of MaxEntIRL at {top:.0%} "
        f"({results.fmt_iters(*paper['erb+eqb'][top])} vs "
        f"{results.fmt_iters(*paper['none'][top])})",
        f"{verdict[ours_top]}: {results.fmt_iters(*ours['erb+eqb'][top])} vs "
        f"{results.fmt_iters(*ours['none'][top])}; all pairs: {counts['agree']} agree, "
        f"{counts['disagree']} disagree, {counts['cannot tell']} cannot tell",
        "cannot tell" if ours_top is None else "yes" if ours_top == paper_top else "no",
    ],
    [
        "EQB stability",
        "(only first iterations at a level)",
        f"the paper's EQB stays at the top level in {stays} of the later iterations",
        "-",
    ],
]
display(Markdown(reproduction.markdown_table(["section", "the paper", "here", "same?"], summary)))

# %% [markdown]
# ## Try this
#
# Each item has a hint and a worked solution; open them after you have tried. The answers come
# from the committed files under `results/` that this notebook reads, and from the toy's
# recompute cells run at full size.
#
# 1. Set `RECOMPUTE = True` and run the toy sections (1 to 3): do the new curves equal the
#    committed ones, and does `claims` give the same verdicts?
#
#    <details><summary>Hint</summary>
#
#    Each recompute cell prints the largest difference between its curves and the committed
#    `curves.csv`, which keeps six decimals: a rerun that is the same bit for bit differs by at
#    most 5e-7. The claims' recompute cell puts the committed and the recomputed verdicts side by
#    side. Each recompute cell says first what it costs.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    The same from a terminal (`DIR` any new folder):
#
#    ```bash
#    python -m toytree figures --workers 2 --out DIR
#    python -m toytree claims --from DIR
#    python diagnostics/shaky_hands.py
#    ```
#
#    Yes, to the rounding of the file. The tree grid's new curves differ from the committed ones
#    by at most 5.0e-07, which is the six-decimal rounding of `curves.csv`: the learner is
#    deterministic for a seed. The shaky-hands curves differ by 0.0e+00 (their Monte-Carlo
#    returns, over 100 episodes, are multiples of 0.01, which six decimals hold exactly), and the
#    diagnosis script prints the same text as the committed `shaky_hands_diagnosis.txt`. The
#    claims on the recomputed curves give the committed verdicts claim by claim, (a) FAIL,
#    (b) PASS, (c) PASS, (d) PASS: 3 of 4 claims PASS, as in `claims.txt`.
#
#    </details>
#
# 2. `python -m mujoco_exp report results/mujoco/Hopper-v5-fixed --out /tmp/hopper --iterations 30`
#    compares the three methods at half the budget. Which of the sentences of section 4 change?
#
#    <details><summary>Hint</summary>
#
#    `--iterations 30` cuts every run to its first 30 iterations. Which of section 4's numbers
#    depend on where the runs stop? To get the sentences themselves at that budget, pass
#    `iterations=30` to `results.load_groups` in section 4's first cell and run the next ones
#    again.
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    ```python
#    with contextlib.chdir(ROOT):
#        hopper = results.load_groups([str(HOPPER)], iterations=30)
#    ```
#
#    The speed-ups and where the runs end; no order changes. ERB+EQB's mean curve reaches 50%,
#    70% and 90% of the expert's return at iterations 4, 4 and 8 at either budget. Of the 9
#    comparisons, ours agree with the paper's order in 7, disagree in 0 and cannot tell in 2 over
#    60 iterations (ERB against MaxEntIRL at 70% and 90%: neither got there); over 30 they agree
#    in 7 and cannot tell in 2 as well, but only just: ERB's mean curve gets to 50% at iteration
#    30, the last one kept, and MaxEntIRL's at 53, after the cut. ERB+EQB's speed-up over
#    MaxEntIRL is a lower bound wherever MaxEntIRL never got there: at the three levels it is
#    13.25x, > 15.00x and > 7.50x over 60 iterations, and it becomes > 7.50x, > 7.50x and > 3.75x
#    over 30 (the paper's: 21.00x, 18.00x and more than 10.53x). The table of where each run
#    ends changes most. Over iterations 26 to 30: MaxEntIRL at 1078 (34% of the expert's return),
#    ERB at 1446 (45%), ERB+EQB at 1021 (32%): ERB+EQB, ahead of both at 10 iterations and at 60,
#    is behind both here, in one of its falls (section 5 counts them).
#
#    </details>
#
# 3. `python -m toytree claims --sensitivity` reruns the claims under every alternative of the
#    choices the paper leaves open (`results/toytree/sensitivity.txt`). Is there a setting under
#    which claim (a) passes?
#
#    <details><summary>Hint</summary>
#
#    The committed table answers without a rerun: its first verdict column is claim (a). Then
#    read claim (a)'s rule in section 3's table: how far is the toy from it, and what limits the
#    last stretch to 90% of the expert's return for every method alike?
#
#    </details>
#
#    <details><summary>Solution</summary>
#
#    No. Claim (a) FAILs under all 18 settings of the table: the `ToyConfig` defaults and each of
#    the 17 alternatives (reward weighting, the policy step at expert states, the step
#    normalisation, EQB's entropy terms, n, the batch size, the iteration budget and the
#    shaky-hands choices). The rule asks ERB to need at least 1.5 times as many iterations to 90%
#    of the expert's return as ERB+EQB; with the defaults it needs 1.05 times as many (T90 790
#    against 752 at b = 10, 855 against 816 at b = 15, `claims.txt`). ERB+EQB is well ahead
#    mid-run (its area under the curve is 0.081 and 0.105 larger at eta_pi = 1e-4, claim (b)),
#    but the last stretch to 90% waits for the learned reward of the deepest level, which grows
#    by at most eta_r = 0.01 per iteration whatever the method.
#
#    </details>
