"""The EQB stability study drawn for a lecture room: one panel per group of variants.

``figures.plot_diagnostics`` puts every variant of a study on each of six diagnostics, which is
what a report needs and what nobody can read from the back of a room (ten lines, a small
legend, and a diverging run that flattens the rest). ``plot_variant_groups`` draws two figures
instead, the critic loss and the deterministic return, each with one panel per group of
variants (``VARIANT_GROUPS``: variants that change the same part of EQB), the paper's EQB in
every panel as the reference, one colour and line style per variant, large type, and the
legend inside its own panel. A run whose critic loss leaves the scale of the others
(``DIVERGED_FACTOR``) is clipped at the top of its panel and labelled with its largest value.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mujoco_exp.results import Group

REFERENCE = ""  # the paper's EQB: the method label with no variant tag
# (panel title, variant tags): the tag is what ``load_groups`` puts in brackets after the method
VARIANT_GROUPS = (
    ("the soft maximum's parts", ("no a'_E", "hard-max", "soft-max-minus-log2", "sac-plus-bonus")),
    ("the entropy terms", ("entropy-kept", "policy-entropy-kept")),
    ("the temperature", ("alpha_E=0.2", "auto alpha")),
    ("the reward", ("frozen r",)),
)
FONT = 15  # points, at the figure's own size; the figure is drawn at DPI for the screen
DPI = 100
LINE = 2.5
DIVERGED_FACTOR = 100.0  # a critic loss this many times the other runs' largest is off scale


def variant_tag(method: str) -> str:
    """The bracketed tag of a method label ("maxentirl/erb+eqb [hard-max]" -> "hard-max")."""
    return method[method.index("[") + 1 : method.rindex("]")] if "[" in method else REFERENCE


def panels(groups: list[Group]) -> list[tuple[str, list[Group]]]:
    """(title, members) per panel: the reference first in each, then the group's variants that
    ``groups`` holds; variants in no group of ``VARIANT_GROUPS`` get a panel of their own."""
    by_tag = {variant_tag(g.method): g for g in groups}
    reference = [by_tag[REFERENCE]] if REFERENCE in by_tag else []
    grouped = {t for _, tags in VARIANT_GROUPS for t in tags}
    out = [
        (title, reference + [by_tag[t] for t in tags if t in by_tag])
        for title, tags in VARIANT_GROUPS
        if any(t in by_tag for t in tags)
    ]
    rest = [g for t, g in sorted(by_tag.items()) if t != REFERENCE and t not in grouped]
    if rest:
        out.append(("other variants", reference + rest))
    return out


def off_scale(curves: dict[str, np.ndarray]) -> tuple[float, set[str]]:
    """The top of the critic-loss scale and the runs above it: a mean curve whose largest value
    is more than ``DIVERGED_FACTOR`` times the largest of all the others is off the scale."""
    peak = {m: float(np.nanmax(c)) if np.isfinite(c).any() else np.nan for m, c in curves.items()}
    diverged = set()
    for method, value in peak.items():
        others = [v for m, v in peak.items() if m != method and np.isfinite(v)]
        if others and value > DIVERGED_FACTOR * max(others):
            diverged.add(method)
    kept = [v for m, v in peak.items() if m not in diverged and np.isfinite(v)]
    return (2.0 * max(kept) if kept else 1.0), diverged


def _style(tag: str) -> dict:
    """The reference in ERB+EQB's style (``toytree.style``, as in every figure of both
    packages); every other variant a colour, a line style and a marker of its own from the
    shared cycle, the same in every panel (its place in ``VARIANT_GROUPS``, then by name)."""
    from toytree import style

    if tag == REFERENCE:
        return {**style.method_style("erb+eqb"), "marker": None}
    order = [t for _, tags in VARIANT_GROUPS for t in tags]
    markers = len(style.CYCLE_MARKERS)
    k = order.index(tag) if tag in order else len(order) + sum(map(ord, tag)) % markers
    return {**style.cycle_style(k), "markersize": 7}


def _label(g: Group, same_seeds: bool) -> str:
    tag = variant_tag(g.method) or "paper's EQB"
    return tag if same_seeds else f"{tag} ({len(g.seeds)} seeds)"


def plot_variant_groups(groups: list[Group], out: Path) -> list[Path]:
    """``variant_group_figures`` written to ``out`` as ``{name}.png``; their paths."""
    written = []
    for name, fig in variant_group_figures(groups):
        fig.savefig(out / f"{name}.png", dpi=DPI)
        written.append(out / f"{name}.png")
    return written


def variant_group_figures(groups: list[Group]) -> list[tuple[str, Figure]]:
    """Two figures per env, ``{env}-critic-loss-by-variant`` and ``{env}-return-by-variant``:
    the mean over seeds per iteration, one panel per variant group (``panels``). Groups without
    a critic-loss column are left out of the first."""
    from matplotlib.figure import Figure

    drawn = []
    for env in sorted({g.env for g in groups}):
        layout = panels([g for g in groups if g.env == env])
        if not layout:
            continue
        loss = {
            g.method: np.nanmean(g.metrics["loss_q"], 0)
            for _, members in layout
            for g in members
            if "loss_q" in g.metrics and np.isfinite(g.metrics["loss_q"]).any()
        }
        top, diverged = off_scale(loss)
        seed_counts = {len(g.seeds) for _, members in layout for g in members}
        over = f"{min(seed_counts)} seeds" if len(seed_counts) == 1 else "seeds"
        for kind in ("critic-loss", "return"):
            columns = 2 if len(layout) > 1 else 1
            rows = -(-len(layout) // columns)
            fig = Figure(figsize=(5.6 * columns, 6.4 * rows))
            axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False)).ravel()
            for ax, (title, members) in zip(axes, layout, strict=False):
                for index, g in enumerate(members):
                    style = _style(variant_tag(g.method))
                    if kind == "return":
                        y = np.nanmean(g.det, 0) / g.expert
                    elif g.method in loss:
                        y = loss[g.method]
                    else:
                        continue
                    x = np.arange(1, len(y) + 1)
                    label = _label(g, len(seed_counts) == 1)
                    clipped = None
                    if kind == "critic-loss" and g.method in diverged:
                        label += f" (clipped; up to {np.nanmax(y):.0e})"
                        clipped = y >= top
                        y = np.minimum(y, top / 1.05)
                    ax.plot(x, y, lw=LINE if index else LINE + 1, label=label, **style)
                    if clipped is not None:
                        ax.plot(x[clipped], y[clipped], "^", color=style["color"], markersize=14)
                if kind == "return":
                    ax.axhline(0.9, color="grey", lw=2.2, ls="--", label="90% of the expert")
                    ax.set_ylabel("return / expert's", fontsize=FONT)
                else:
                    ax.set_yscale("log")
                    ax.set_ylim(top=top)
                    ax.set_ylabel("critic loss $L_Q$ (log scale)", fontsize=FONT)
                ax.set_title(title, fontsize=FONT + 2)
                ax.set_xlabel("iteration", fontsize=FONT)
                ax.tick_params(labelsize=FONT)
                ax.xaxis.get_major_locator().set_params(integer=True)
                ax.grid(alpha=0.3)
                ax.legend(
                    fontsize=FONT - 1,
                    loc="upper center",
                    bbox_to_anchor=(0.5, -0.16),
                    frameon=False,
                )
            for ax in axes[len(layout) :]:
                ax.set_visible(False)
            what = "critic loss" if kind == "critic-loss" else "deterministic return"
            fig.suptitle(f"{env}: {what}, mean over {over}", fontsize=FONT + 3)
            fig.tight_layout()
            drawn.append((f"{env}-{kind}-by-variant", fig))
    return drawn
