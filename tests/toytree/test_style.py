"""The shared figure style: one colour, line style and marker per method in both packages, type
and lines raised to the back-row floors, and the facts a browser test reads from each PNG."""

from __future__ import annotations

import json
import zlib

import numpy as np
from matplotlib.figure import Figure

from toytree import course, style


def test_a_method_has_the_same_style_in_both_packages_and_styles_tell_methods_apart():
    assert style.method_style("maxentirl/erb+eqb") == style.method_style("erb+eqb")
    assert style.method_style("maxentirl/erb [hard-max]") == style.method_style("erb")
    assert style.method_style("fkl/none") == style.method_style("maxentirl")
    styles = [style.METHOD_STYLES[m] for m in style.METHOD_STYLES]
    for part in ("color", "linestyle", "marker"):
        values = [repr(s[part]) for s in styles]
        assert len(set(values)) == len(values), part
    okabe_ito = set(style.OKABE_ITO.values())
    assert {s["color"] for s in styles} <= okabe_ito
    assert style.OKABE_ITO["bluish green"] not in style.CYCLE_COLORS  # ERB+EQB's own


def small_legend_figure(legend_pt: float) -> Figure:
    fig = Figure(figsize=(8, 3.1))
    ax = fig.subplots()
    ax.plot(np.arange(10), lw=0.5, label="erb", **style.method_style("erb"))
    ax.legend(fontsize=legend_pt)
    return fig


def test_finish_raises_type_and_lines_to_the_floors_of_the_figure_width():
    fig = small_legend_figure(4)
    text_pt, line_pt = style.floors(fig)
    # 20 px when 8 inches are shown 1100 px wide: 20 * 72 * 8 / 1100 points
    assert abs(text_pt - 20 * 72 * 8 / 1100) < 1e-9
    style.finish(fig)
    fig.canvas.draw()
    seen = style.readability(fig)
    assert seen["legend_pt"] == text_pt and seen["tick_pt"] >= text_pt
    assert seen["line_pt"] == line_pt
    wide = Figure(figsize=(16, 4))  # twice as wide, shown as wide: twice the type
    assert abs(style.floors(wide)[0] - 2 * text_pt) < 1e-9


def text_chunks(png: bytes) -> dict[str, str]:
    """The tEXt chunks of a PNG, checked against their CRC."""
    chunks, at = {}, 8
    while at < len(png):
        length = int.from_bytes(png[at : at + 4], "big")
        kind, data = png[at + 4 : at + 8], png[at + 8 : at + 8 + length]
        crc = int.from_bytes(png[at + 8 + length : at + 12 + length], "big")
        assert zlib.crc32(kind + data) == crc
        if kind == b"tEXt":
            key, value = data.split(b"\0", 1)
            chunks[key.decode("latin-1")] = value.decode("latin-1")
        at += 12 + length
    return chunks


def test_the_png_says_its_dpi_and_smallest_type_and_is_twice_the_shown_size():
    fig = small_legend_figure(4)
    png = course.figure_png(fig)
    facts = json.loads(text_chunks(png)[course.READABILITY_KEY])
    assert facts["dpi"] == course.PNG_DPI == 2 * course.DISPLAY_DPI
    assert facts["legend_pt"] == style.floors(fig)[0]
    width = int.from_bytes(png[16:20], "big")  # IHDR
    assert width == round(8 * course.PNG_DPI)
