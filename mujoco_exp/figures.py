"""The report's figures: the return curves of each env's methods (mean and one standard deviation
over seeds) and the per-iteration critic and reward diagnostics of ``metrics.csv``.

Figures are plain ``matplotlib.figure.Figure`` objects, outside pyplot (as in ``toytree.plots``):
no backend to select, and nothing to close when reports are drawn in loops. matplotlib is
imported when a figure is drawn, so ``headline`` and the table readers do not load it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mujoco_exp.results import Group


DIAGNOSTIC_PANELS = (
    ("critic loss L_Q", ("loss_q",), True),
    (
        "squared TD error (solid: expert rows, dashed: learner rows)",
        ("expert_td2", "learner_td2"),
        True,
    ),
    ("Q(s, a)", ("expert_q", "learner_q"), False),
    ("EQB bonus: V - max(Q_m(s', a'_E), Q_m(s', a~'))", ("eqb_bonus",), False),
    ("r(s): mean on expert states minus mean on learner states", ("reward_contrast",), False),
    ("log pi(a~'|s')", ("expert_logp_next", "learner_logp_next"), False),
)


def plot_diagnostics(groups: list[Group], out: Path) -> list[Path]:
    """One figure per env of the per-iteration diagnostics in metrics.csv (means over seeds);
    runs written before the diagnostics existed have no such columns and are left out."""
    from matplotlib.figure import Figure

    from toytree.style import method_style

    written = []
    for env in sorted({g.env for g in groups}):
        members = [g for g in groups if g.env == env and "expert_td2" in g.metrics]
        if not members:
            continue
        fig = Figure(figsize=(15, 7.5))
        axes = fig.subplots(2, 3)
        for ax, (title, columns, log) in zip(axes.flat, DIAGNOSTIC_PANELS, strict=True):
            for g in members:
                m = dict(g.metrics)
                m["reward_contrast"] = m["reward_expert_mean"] - m["reward_learner_mean"]
                for style, column in zip(("-", "--"), columns, strict=False):
                    x = np.arange(1, m[column].shape[1] + 1)
                    ax.plot(
                        x,
                        np.nanmean(m[column], 0)
                        if np.isfinite(m[column]).any()
                        else np.full(len(x), np.nan),
                        style,
                        color=method_style(g.method)["color"],
                        marker=method_style(g.method)["marker"],
                        label=g.method if style == "-" else None,
                    )
            ax.set_title(title)
            ax.set_xlabel("iteration")
            ax.xaxis.get_major_locator().set_params(integer=True)
            if log:
                ax.set_yscale("log")
        axes.flat[0].legend()
        written.append(save_figure(fig, out / f"{env}-diagnostics.png"))
    return written


def save_figure(fig: Figure, path: Path) -> Path:
    """Write a report figure in the shared style of both packages (``toytree.style.finish``:
    type and lines sized for the width it is shown at, then laid out)."""
    from toytree.style import finish

    finish(fig).savefig(path, dpi=110)
    return path


def plot(groups: list[Group], out: Path) -> list[Path]:
    """One figure per env: deterministic and stochastic return per iteration, each method's mean
    and one standard deviation over its seeds, against the expert level: the demonstrations'
    average return (the paper's Table 2)."""
    from matplotlib.figure import Figure

    from toytree.style import EXPERT_STYLE, method_style

    written = []
    for env in sorted({g.env for g in groups}):
        fig = Figure(figsize=(11, 4))
        axes = fig.subplots(1, 2, sharey=True)
        for ax, kind in zip(axes, ("det", "stoch"), strict=True):
            for g in (g for g in groups if g.env == env):
                curves = getattr(g, kind)
                x = np.arange(1, curves.shape[1] + 1)
                mean, std = curves.mean(0), curves.std(0)
                n = len(g.seeds)
                style = method_style(g.method)
                ax.plot(
                    x, mean, lw=2.5, label=f"{g.method} ({n} seed{'s' if n > 1 else ''})", **style
                )
                ax.fill_between(x, mean - std, mean + std, color=style["color"], alpha=0.2)
            expert = next(g.expert for g in groups if g.env == env)
            ax.axhline(expert, lw=2, label="expert (demonstrations' return)", **EXPERT_STYLE)
            ax.set_title(f"{env}: {'deterministic' if kind == 'det' else 'stochastic'} return")
            ax.set_xlabel("iteration (5000 SAC env steps each)")
            ax.xaxis.get_major_locator().set_params(integer=True)
        axes[0].set_ylabel("return")
        axes[0].legend()
        written.append(save_figure(fig, out / f"{env}.png"))
    return written
