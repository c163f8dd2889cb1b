"""Notebook 07's EQB stability figures (``mujoco_exp.variant_figures``), drawn from the committed
study: one panel per variant group with the paper's EQB in each, every variant once, the
diverging run clipped and labelled, and type a back row can read."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest

from mujoco_exp import variant_figures
from mujoco_exp.results import load_groups
from tests.helpers.course_build import ROOT

STUDY = ROOT / "results" / "mujoco" / "Hopper-v5-eqb-stability"
SHOWN_WIDTH_PX = 1000  # about what a notebook output is wide at 1280x720 with the sidebar shut


@pytest.fixture(scope="module")
def groups():
    with contextlib.chdir(ROOT):
        return load_groups([str(STUDY)])


def test_one_panel_per_variant_group_each_variant_once_the_reference_in_every_panel(groups):
    layout = variant_figures.panels(groups)
    assert [title for title, _ in layout] == [title for title, _ in variant_figures.VARIANT_GROUPS]
    for _, members in layout:
        assert members[0].method == "maxentirl/erb+eqb" and len(members) <= 5
    shown = [g.method for _, members in layout for g in members[1:]]
    assert sorted(shown) == sorted(g.method for g in groups if g.method != "maxentirl/erb+eqb")


def test_the_diverging_run_is_clipped_marked_and_labelled_with_its_largest_value(groups):
    loss = {g.method: np.nanmean(g.metrics["loss_q"], 0) for g in groups}
    top, diverged = variant_figures.off_scale(loss)
    assert diverged == {"maxentirl/erb+eqb [entropy-kept]"}
    assert top < 100 and top > max(np.nanmax(v) for m, v in loss.items() if m not in diverged)
    (_, fig), _ = variant_figures.variant_group_figures(groups)
    panel = next(ax for ax in fig.axes if ax.get_title() == "the entropy terms")
    assert panel.get_ylim()[1] == pytest.approx(top)
    labels = [t.get_text() for t in panel.get_legend().get_texts()]
    assert any(label.startswith("entropy-kept (clipped; up to 3e+11)") for label in labels)
    for line in panel.get_lines():  # nothing drawn above the top of the scale
        assert np.nanmax(line.get_ydata()) <= top


def test_type_and_lines_are_large_at_the_shown_size_and_styles_tell_variants_apart(groups):
    for _, fig in variant_figures.variant_group_figures(groups):
        scale = min(1.0, SHOWN_WIDTH_PX / (fig.get_figwidth() * variant_figures.DPI))
        styles = {}
        for ax in fig.axes:
            texts = ax.get_legend().get_texts() + ax.get_xticklabels() + ax.get_yticklabels()
            assert min(t.get_fontsize() for t in texts) * scale >= 12, fig.get_suptitle()
            for line in ax.get_lines():
                label = line.get_label()
                if label.startswith("_"):  # the clipped run's triangles
                    continue
                assert line.get_linewidth() * scale * variant_figures.DPI / 72 >= 2
                style = (line.get_color(), str(line.get_linestyle()), line.get_marker())
                styles.setdefault(label.split(" (")[0], set()).add(style)
        assert all(len(s) == 1 for s in styles.values()), styles  # the same in every panel
        assert len({next(iter(s)) for s in styles.values()}) == len(styles)  # and unique
