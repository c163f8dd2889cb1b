"""``report RUN_DIR...``: curves and the iterations to 50, 70 and 90% (the paper's Tables 3, 1, 4).

The runs are read by ``mujoco_exp.results`` (grouped by env and method: objective, bootstrap
and, for ERB, the expert fraction); the tables here are drawn from its groups. For a group,
the iterations to reach a level L (50, 70, 90% of the demonstrations' return) is the first
iteration at which the *mean over seeds* of the deterministic return reaches L (the paper's
curves are seed means; ``results.first_reach``, NaN for never); a group that never reaches L
is shown as "> its last iteration". Its spread: each seed's own first iteration at L, and,
with at least ``MIN_SEEDS_FOR_CI`` seeds, a 95% bootstrap interval over resampled seeds.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mujoco_exp.figures import plot, plot_diagnostics
from mujoco_exp.results import (
    FINAL_WINDOW,
    LEVELS,
    Group,
    baseline_of,
    first_reach,
    fmt_iters,
    load_groups,
)
from toytree import paper, stats
from toytree.errors import UserError
from toytree.levels import counted

MIN_SEEDS_FOR_CI = 2
BUDGETS = (10, 20, 40, 60, 100, 200)  # iteration budgets of the interval-estimate tables


def crossing_interval(det: np.ndarray, level: float) -> tuple[float, float]:
    """95% bootstrap interval over resampled seeds of the first iteration at which the mean
    curve reaches ``level`` (a resample that never reaches it counts as last iteration + 1,
    ``toytree.levels.counted``)."""
    last = det.shape[1]

    def crossing(idx: np.ndarray) -> float:
        return float(counted(first_reach(det[idx].mean(0), level), last))

    return stats.seed_interval(len(det), crossing)


def speedup(base: float, base_last: int, ours: float, our_last: int) -> str:
    """``base / ours`` as "1.23x", where each is a first iteration at a level (NaN: not within
    its ``_last`` iterations): "> x" or "< x" with a bound where one never got there, "n/a"
    where neither did."""
    if np.isnan(ours):
        return "n/a" if np.isnan(base) else f"< {base / our_last:.2f}x"
    if np.isnan(base):
        return f"> {base_last / ours:.2f}x"
    return f"{base / ours:.2f}x"


def paired_speedup(g: Group, base: Group, level: float) -> str:
    """The speed-up of ``g`` over ``base`` at ``level`` (a return), on the seeds both hold:
    ``speedup`` of the iterations their seed means first reach it. Where the seed sets
    differ the cell names the shared ones, since a mean over other seeds is another
    experiment (a seed that happens to be slow would count on one side only)."""
    shared = sorted(set(g.seeds) & set(base.seeds))
    if not shared:
        return "n/a (no shared seed)"

    def mean_curve(group: Group) -> np.ndarray:
        return group.det[[group.seeds.index(s) for s in shared]].mean(0)

    cell = speedup(
        first_reach(mean_curve(base), level),
        base.det.shape[1],
        first_reach(mean_curve(g), level),
        g.det.shape[1],
    )
    if shared == sorted(g.seeds) == sorted(base.seeds):
        return cell
    return f"{cell} on seed{'s' * (len(shared) > 1)} {', '.join(map(str, shared))}"


def table(groups: list[Group], level: float) -> list[str]:
    """Markdown table rows for one level: iterations, spread and speed-up over ``none``."""
    lines = [
        f"### Iterations to {level:.0%} of the demonstrations' return "
        f"(the paper's Table {paper.level_table(level)})",
        "",
        "| env | method | seeds | iterations | per seed | 95% CI | speed-up vs none |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        last = g.det.shape[1]
        ours = first_reach(g.det.mean(0), level * g.expert)
        base = baseline_of(g, groups)
        per_seed = ", ".join(fmt_iters(first_reach(c, level * g.expert), last) for c in g.det)
        ci = "-"
        if len(g.seeds) >= MIN_SEEDS_FOR_CI:
            lo, hi = crossing_interval(g.det, level * g.expert)
            ci = f"[{lo:.0f}, {hi:.0f}]" + (" (censored)" if hi > last else "")
        up = "-"
        if base is not None and base is not g:
            up = paired_speedup(g, base, level * g.expert)
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {fmt_iters(ours, last)} | "
            f"{per_seed} | {ci} | {up} |"
        )
    return lines


def final_table(groups: list[Group], window: int = FINAL_WINDOW) -> list[str]:
    """Markdown rows: the deterministic return averaged over each seed's last ``window``
    iterations, as a share of the expert's; a method that reaches a level and falls back shows
    here, where the iterations-to-level tables cannot see it."""
    lines = [
        f"### Deterministic return over the last {window} iterations",
        "",
        "| env | method | seeds | iterations | mean (% of the demonstrations' return) | per seed |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        per_seed = g.det[:, -window:].mean(1)
        seeds = ", ".join(f"{v:.0f}" for v in per_seed)
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {g.det.shape[1]} | "
            f"{per_seed.mean():.0f} ({per_seed.mean() / g.expert:.0%}) | {seeds} |"
        )
    return lines


def normalised_scores(g: Group, budget: int) -> np.ndarray:
    """Per seed: the deterministic return over iterations ``budget - FINAL_WINDOW + 1`` to
    ``budget``, as a share of the demonstrations' return (a window, so one lucky evaluation
    does not decide)."""
    return g.det[:, max(budget - FINAL_WINDOW, 0) : budget].mean(1) / g.expert


def interval_table(groups: list[Group]) -> list[str]:
    """Markdown rows: the IQM of the normalised return (a share of the demonstrations') at
    each budget the runs reach, with its 95% bootstrap interval over seeds, and the probability
    that a seed of the method beats a seed of MaxEntIRL alone (``none``) at that budget, with
    its interval (the two methods' seeds resampled separately)."""
    lines = [
        "### Interval estimates: return as a share of the demonstrations' (mean of the "
        f"{FINAL_WINDOW} iterations up to each budget), IQM over seeds [95% CI]; "
        "P(improvement) over none",
        "",
        "| env | method | seeds | budget | IQM [95% CI] | P(improvement over none) [95% CI] |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        base = baseline_of(g, groups)
        for budget in (b for b in BUDGETS if b <= g.det.shape[1]):
            x = normalised_scores(g, budget)
            value = stats.show(stats.iqm(x), *stats.interval((x,), stats.iqm))
            p = "-"
            if base is not None and base is not g and budget <= base.det.shape[1]:
                y = normalised_scores(base, budget)
                p = stats.show(
                    stats.probability_of_improvement(x, y),
                    *stats.interval((x, y), stats.probability_of_improvement),
                )
            lines.append(f"| {g.env} | {g.method} | {len(g.seeds)} | {budget} | {value} | {p} |")
    return lines


def stays_fraction(curve: np.ndarray, level: float) -> float:
    """Share of the iterations from the first one at ``level`` (inclusive) to the last that are
    at ``level`` or above: 1 for a method that stays, NaN for one that never gets there."""
    first = first_reach(curve, level)
    return float("nan") if np.isnan(first) else float(np.mean(curve[int(first) - 1 :] >= level))


@dataclass(frozen=True)
class Staying:
    """A group's seeds at one level: each seed's first iteration at it (NaN: never) and the
    share of its later iterations at or above it (``stays_fraction``; NaN: never got there)."""

    iterations: int
    first: list[float]
    stays: list[float]

    @property
    def every_seed(self) -> bool:
        """Whether every seed got to the level."""
        return not np.isnan(self.first).any()

    @property
    def no_seed(self) -> bool:
        """Whether no seed got to the level."""
        return bool(np.isnan(self.first).all())


def staying(groups: list[Group], level: float) -> dict[str, Staying]:
    """``Staying`` of each group (by method) at ``level``, a share of the expert's return."""
    return {
        g.method: Staying(
            g.det.shape[1],
            [first_reach(c, level * g.expert) for c in g.det],
            [stays_fraction(c, level * g.expert) for c in g.det],
        )
        for g in groups
    }


def mean_after_seeds(g: Group, level: float) -> tuple[list[float], float, np.ndarray] | None:
    """Where the mean curve over seeds first reaches ``level`` (a share of the expert's
    return) later than every one of its seeds: each seed's first iteration, the mean's, and
    the seeds' returns as shares of the expert's, a row per iteration from the first seed's
    to the mean's. None where it does not happen (or a seed or the mean never gets there)."""
    firsts = [first_reach(c, level * g.expert) for c in g.det]
    mean_first = first_reach(g.det.mean(0), level * g.expert)
    if np.isnan(mean_first) or np.isnan(firsts).any() or mean_first <= max(firsts):
        return None
    return firsts, mean_first, g.det[:, int(min(firsts)) - 1 : int(mean_first)].T / g.expert


def loss_slope(loss: np.ndarray) -> float:
    """Least-squares slope of the critic loss per iteration (NaN with fewer than 2 points)."""
    ok = np.isfinite(loss)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.flatnonzero(ok) + 1.0, loss[ok], 1)[0])


def stability_table(groups: list[Group], level: float = 0.9) -> list[str]:
    """Markdown rows: how a method stays once it gets to ``level``, and how its critic loss
    moves (the EQB stability study's measures), per seed."""
    lines = [
        f"### Staying at {level:.0%} of the demonstrations' return, and the critic loss",
        "",
        "| env | method | seeds | iterations | first at level | share of later iterations "
        "at level | critic-loss slope per iteration | critic loss, last iteration |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        last = g.det.shape[1]
        loss = g.metrics.get("loss_q", np.full_like(g.det, np.nan))
        first = ", ".join(fmt_iters(first_reach(c, level * g.expert), last) for c in g.det)
        stays = ", ".join(
            "-" if np.isnan(v) else f"{v:.0%}"
            for v in (stays_fraction(c, level * g.expert) for c in g.det)
        )
        slopes = ", ".join(f"{round(loss_slope(seed_loss), 3) + 0.0:+.3f}" for seed_loss in loss)
        finals = ", ".join(f"{v:.3g}" for v in loss[:, -1])
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {last} | {first} | {stays} | "
            f"{slopes} | {finals} |"
        )
    return lines


def report(
    paths: list[str], out: str, expert_override: float | None = None, iterations: int | None = None
) -> str:
    """The report's text; report.md and the figures are written to ``out`` (see
    ``write_report``). Refused, with nothing written, when no run has finished an iteration."""
    groups = load_groups(paths, expert_override, iterations)
    out_dir = Path(out)
    if not groups:
        raise UserError(
            f"no run under {' '.join(paths)} has finished an iteration: no report to write "
            f"(what {out_dir} holds is left as it is)"
        )
    lines = [
        "Expert returns: the demonstrations' average return, which every level and share "
        f"below is a share of (the paper's Table {paper.EXPERT_TABLE}), and the expert's "
        "fresh deterministic evaluation:",
        "",
        "| env | demonstrations | fresh deterministic evaluation |",
        "| --- | --- | --- |",
        *sorted({f"| {g.env} | {g.expert:.1f} | {g.expert_evaluated:.1f} |" for g in groups}),
        "",
    ]
    for level in LEVELS:
        lines += table(groups, level) + [""]
    lines += final_table(groups) + [""]
    lines += interval_table(groups) + [""]
    lines += stability_table(groups) + [""]
    left_out = [run for g in groups for run in g.left_out]
    if left_out:
        lines += ["Left out (their groups hold finished runs):", *(f"- {r}" for r in left_out), ""]
    text = "\n".join(lines)
    for path in write_report(out_dir, text, groups):
        text += f"\nfigure: {path}"
    return text


def write_report(out_dir: Path, text: str, groups: list[Group]) -> list[Path]:
    """report.md and the figures, drawn into a temporary folder inside ``out_dir`` and then
    renamed over the old ones: a failed write (a full disk) leaves the old report whole and
    no temporary file behind. Returns the figures' paths."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=out_dir, prefix=".report-"))
    except OSError as e:
        raise UserError(f"cannot write the report to {out_dir}: {e.strerror or e}") from None
    try:
        (staging / "report.md").write_text(text)
        figures = plot(groups, staging) + plot_diagnostics(groups, staging)
        for path in [staging / "report.md", *figures]:
            os.replace(path, out_dir / path.name)
    except OSError as e:
        raise UserError(
            f"cannot write the report to {out_dir}: {e.strerror or e}; the old report is kept"
        ) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out_dir / path.name for path in figures]
