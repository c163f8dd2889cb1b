"""``headline STUDY...``: one table over tasks, our iterations to 50/70/90% beside the paper's.

A row per task and method: the iterations until the mean deterministic return over seeds
reaches 50, 70 and 90% of the expert's, which is, as in the paper, the demonstrations' average
return (each seed's own first iteration in brackets, "> N" where it never does in the N
iterations run), the paper's number for the same cell (its Tables 3, 1 and 4, MaxEntIRL on the
v2 tasks), the speed-up over the method without bootstrapping at 70% (ours on the seeds both
methods hold, and the paper's), the return over the last ``FINAL_WINDOW`` iterations (the
paper's tables do not say whether a method stays), and the expert returns: our
demonstrations' average return, our expert's in a fresh deterministic evaluation, and the
paper's demonstrations' average return (its Table 2).
Only runs that hold all their configured iterations are counted; the others (still running,
or stopped by a divergence guard, which leaves ``stopped.json``) are listed under the table.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from mujoco_exp.report import (
    FINAL_WINDOW,
    LEVELS,
    Group,
    baseline_of,
    find_runs,
    first_reach,
    fmt_iters,
    load_groups,
    paired_speedup,
    still_going,
)
from mujoco_exp.run_folder import STOPPED_FILE
from mujoco_exp.studies import metrics_rows
from mujoco_exp.transfer import TransferResult, control_line, transfer_cell, transfer_results
from toytree.errors import UserError

# Iterations to recover 50 / 70 / 90% of the deterministic expert return, MaxEntIRL and its
# recipes on the v2 tasks (the paper's Tables 3, 1 and 4); inf where it says "> N".
PAPER_ITERATIONS: dict[str, dict[str, tuple[float, float, float]]] = {
    "Hopper": {"none": (84, 126, math.inf), "erb": (41, 83, 140), "erb+eqb": (4, 7, 19)},
    "HalfCheetah": {"none": (190, 245, 331), "erb": (183, 234, 299), "erb+eqb": (80, 115, 180)},
    "Walker2d": {"none": (221, 296, math.inf), "erb": (134, 160, 207), "erb+eqb": (56, 88, 98)},
    "Ant": {"none": (201, 242, math.inf), "erb": (114, 129, 165), "erb+eqb": (75, 93, 121)},
}
# The "> N" bounds of those inf entries, as printed in the paper.
PAPER_CENSORED = {("Hopper", "none"): 200, ("Walker2d", "none"): 438, ("Ant", "none"): 284}
# The paper's expert returns (its demonstrations' average return, v2 tasks: Table 2).
PAPER_EXPERT = {"Hopper": 3497.89, "HalfCheetah": 12559.94, "Walker2d": 5283.72, "Ant": 5928.87}
METHOD_NAMES = {"none": "{o}", "erb": "{o} + ERB", "erb+eqb": "{o} + ERB + EQB", "sqil": "SQIL"}
OBJECTIVE_NAMES = {
    "maxentirl": "MaxEntIRL",
    "fkl": "f-IRL FKL",
    "rkl": "f-IRL RKL",
    "js": "f-IRL JS",
}


def task_of(env: str) -> str:
    """The paper's task name of a gymnasium env id ("Hopper-v5" -> "Hopper")."""
    return env.split("-v")[0]


def paper_cell(group: Group, level_index: int) -> float | None:
    """The paper's iterations for this group's task, method and level; None where the paper
    has no table for it (f-IRL, a variant of EQB, a task it did not run)."""
    objective, _, rest = group.method.partition("/")
    if objective != "maxentirl" or rest != group.bootstrap:  # variants carry "[...]"
        return None
    row = PAPER_ITERATIONS.get(task_of(group.env), {}).get(group.bootstrap)
    return None if row is None else row[level_index]


def paper_text(group: Group, value: float | None) -> str:
    if value is None:
        return "-"
    if math.isinf(value):
        return f"> {PAPER_CENSORED[(task_of(group.env), group.bootstrap)]}"
    return str(int(value))


def method_label(group: Group) -> str:
    """ "MaxEntIRL + ERB + EQB", with any variant's tag kept ("[hard-max]")."""
    objective, _, rest = group.method.partition("/")
    tag = rest[len(group.bootstrap) :]
    name = METHOD_NAMES[group.bootstrap].format(o=OBJECTIVE_NAMES.get(objective, objective))
    return name + tag


def level_cell(group: Group, level: float) -> str:
    """Ours at one level: the seed mean's first iteration, then each seed's in brackets."""
    last = group.det.shape[1]
    ours = fmt_iters(first_reach(group.det.mean(0), level * group.expert), last)
    per_seed = [fmt_iters(first_reach(c, level * group.expert), last) for c in group.det]
    if len(per_seed) > 1 and len(set(per_seed)) == 1 and per_seed[0].startswith(">"):
        return f"{ours} (all {per_seed[0]})"
    return f"{ours} ({', '.join(per_seed)})"


def speedup_cell(group: Group, groups: list[Group]) -> str:
    """The speed-up at 70% over the same objective without bootstrapping: ours (paper's)."""
    base = baseline_of(group, groups)
    if base is None or base is group:
        return "-"
    ours = paired_speedup(group, base, 0.7 * group.expert)
    paper_ours, paper_base = paper_cell(group, 1), paper_cell(base, 1)
    if paper_ours is None or paper_base is None:
        return ours
    if math.isinf(paper_base):
        bound = PAPER_CENSORED[(task_of(base.env), base.bootstrap)]
        return f"{ours} (paper > {bound / paper_ours:.2f}x)"
    return f"{ours} (paper {paper_base / paper_ours:.2f}x)"


def headline_table(groups: list[Group], transfers: list[TransferResult] = ()) -> list[str]:
    """Markdown lines of the headline table (see the module docstring); with ``transfers``,
    a column of what the methods' rewards teach a fresh SAC (``mujoco_exp.transfer``)."""
    lines = [
        "| task | method | seeds | iterations run | "
        + " | ".join(f"{level:.0%} ours (per seed) | {level:.0%} paper" for level in LEVELS)
        + f" | speed-up at 70% (paper) | last {FINAL_WINDOW} iterations, % of expert"
        " | expert: our demos (fresh evaluation; paper's demos) |"
        + (
            " reward transfer: a fresh SAC on the reward of iteration N, % of expert |"
            if transfers
            else ""
        ),
        "| --- " * (7 + 2 * len(LEVELS) + bool(transfers)) + "|",
    ]
    for g in groups:
        cells = []
        for k, level in enumerate(LEVELS):
            cells += [level_cell(g, level), paper_text(g, paper_cell(g, k))]
        final = g.det[:, -FINAL_WINDOW:].mean(1) / g.expert
        paper_expert = PAPER_EXPERT.get(task_of(g.env))
        expert = f"{g.expert:.0f} ({g.expert_evaluated:.0f}"
        expert += f"; {paper_expert:.0f})" if paper_expert else ")"
        lines.append(
            f"| {g.env} | {method_label(g)} | {len(g.seeds)} | {g.det.shape[1]} | "
            + " | ".join(cells)
            + f" | {speedup_cell(g, groups)} | {np.mean(final):.0%} "
            f"({', '.join(f'{v:.0%}' for v in final)}) | {expert} |"
            + (f" {transfer_cell(g.method, g.env, transfers, g.expert)} |" if transfers else "")
        )
    return lines


def split_finished(paths: list[str]) -> tuple[list[Path], list[str]]:
    """The IRL run folders under ``paths`` that hold all their configured iterations, and a
    line for each of the others: stopped by a guard (its ``stopped.json``), or still going."""
    finished, unfinished = [], []
    for run in find_runs(paths):
        config = json.loads((run / "config.json").read_text())
        wanted, done = config.get("iterations", 0), metrics_rows(run)
        if (run / STOPPED_FILE).exists():
            reason = json.loads((run / STOPPED_FILE).read_text())["reason"]
            unfinished.append(f"- {run}: stopped after {done} of {wanted} iterations: {reason}")
        elif still_going(run, config, done):
            unfinished.append(f"- {run}: {done} of {wanted} iterations, not finished")
        else:
            finished.append(run)
    return finished, unfinished


def headline(paths: list[str]) -> str:
    """The headline table of every finished IRL run under ``paths``, as Markdown text, with
    the other runs listed under it (a run still going would cut its group short)."""
    finished, unfinished = split_finished(paths)
    if not finished:
        raise UserError(f"no finished IRL run under {' '.join(paths)}")
    groups = load_groups([str(run) for run in finished])
    transfers = [r for path in paths for r in transfer_results(path)]
    lines = headline_table(groups, transfers)
    controls = [
        control_line(env, transfers, g.expert) for env, g in {g.env: g for g in groups}.items()
    ]
    if any(controls):
        lines += ["", *filter(None, controls)]
    if unfinished:
        lines += ["", "Not counted:", *unfinished]
    return "\n".join(lines)
