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

``paper_order`` and ``agreement`` set the paper's order of the methods beside ours, level by
level (notebook 7's comparison).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mujoco_exp.report import paired_speedup, speedup
from mujoco_exp.results import (
    FINAL_WINDOW,
    LEVELS,
    PAPER_EXPERT,
    Group,
    ahead_of,
    baseline_of,
    first_reach,
    fmt_iters,
    level_firsts,
    load_groups,
    paper_cell,
    paper_iterations,
    split_finished,
    task_of,
)
from mujoco_exp.transfer import TransferResult, control_line, transfer_cell, transfer_results
from toytree.errors import UserError

METHOD_NAMES = {"none": "{o}", "erb": "{o} + ERB", "erb+eqb": "{o} + ERB + EQB", "sqil": "SQIL"}
OBJECTIVE_NAMES = {
    "maxentirl": "MaxEntIRL",
    "fkl": "f-IRL FKL",
    "rkl": "f-IRL RKL",
    "js": "f-IRL JS",
}
# The pairs of the paper's methods whose order notebook 7 compares, the first ahead or not.
PAIRS = (("erb+eqb", "erb"), ("erb", "none"), ("erb+eqb", "none"))


def paper_text(cell: tuple[float, int] | None) -> str:
    """A ``paper_cell`` as the table shows it: the number, "> N", or "-" where there is none."""
    return "-" if cell is None else fmt_iters(*cell)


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
    return f"{ours} (paper {speedup(*paper_base, *paper_ours)})"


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
            cells += [level_cell(g, level), paper_text(paper_cell(g, k))]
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


@dataclass(frozen=True)
class LevelOrder:
    """The paper's methods at one level, the paper's runs beside ours: ERB+EQB's speed-up over
    MaxEntIRL (``report.speedup``), and for each of ``PAIRS`` whether the first is ahead
    (fewer iterations), as (the paper's, ours) (``results.ahead_of``: None, cannot tell)."""

    level: float
    paper_speedup: str
    our_speedup: str
    pairs: dict[tuple[str, str], tuple[bool | None, bool | None]]


def paper_order(groups: list[Group]) -> list[LevelOrder]:
    """``LevelOrder`` at each of ``LEVELS`` for the groups of one env that run the paper's
    methods (MaxEntIRL alone, with ERB, with ERB+EQB; variants are left out)."""
    ours = {g.bootstrap: level_firsts(g) for g in groups if paper_cell(g, 0) is not None}
    paper = paper_iterations(groups[0].env)
    orders = []
    for level in LEVELS:
        p = {b: paper[b][level] for b in paper}
        o = {b: ours[b][level] for b in ours}
        pairs = {(a, b): (ahead_of(*p[a], *p[b]), ahead_of(*o[a], *o[b])) for a, b in PAIRS}
        orders.append(
            LevelOrder(
                level,
                speedup(*p["none"], *p["erb+eqb"]),
                speedup(*o["none"], *o["erb+eqb"]),
                pairs,
            )
        )
    return orders


def agreement(orders: list[LevelOrder]) -> dict[str, int]:
    """Of the pairs' orders in ``orders``: how many ours agree with the paper's in, disagree
    in, and cannot tell (ours do not order the pair: ``results.ahead_of`` is None)."""
    counts = {"agree": 0, "disagree": 0, "cannot tell": 0}
    for order in orders:
        for on_paper, on_ours in order.pairs.values():
            key = (
                "cannot tell" if on_ours is None else "agree" if on_ours == on_paper else "disagree"
            )
            counts[key] += 1
    return counts
