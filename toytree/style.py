"""One figure style for both packages, sized for the back row of a lecture room.

Every method has one colour (Okabe and Ito's colour-blind-safe palette), one line style and one
marker (``METHOD_STYLES``), the same in every figure of ``toytree`` and ``mujoco_exp``.
``finish`` gives a figure its floors before it is written: text and lines sized for the width
the figure is shown at (``SHOWN_COLUMN_PX``: a figure fills the page's column, whatever its size
in inches), so a wide figure gets larger type than a narrow one. ``readability`` reads back what
a figure holds (the smallest tick label, legend text and line, in points); ``course`` writes it
into each PNG so that a browser test can compute their shown sizes from the displayed width.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.text import Text

# Okabe and Ito (2008), "Color universal design": distinguishable with every common form of
# colour blindness. Yellow is left out: it vanishes on white under a projector.
OKABE_ITO = {
    "orange": "#E69F00",
    "sky blue": "#56B4E9",
    "bluish green": "#009E73",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "reddish purple": "#CC79A7",
    "black": "#000000",
}
# One colour, line style and marker per method, for both packages; ``mujoco_exp`` names its
# methods "objective/bootstrap", and its bootstrap "none" is the plain method (``method_key``).
METHOD_STYLES: dict[str, dict[str, Any]] = {
    "maxentirl": {"color": OKABE_ITO["blue"], "linestyle": "-.", "marker": "o"},
    "erb": {"color": OKABE_ITO["orange"], "linestyle": "--", "marker": "s"},
    "erb+eqb": {"color": OKABE_ITO["bluish green"], "linestyle": "-", "marker": "^"},
    "bc": {"color": OKABE_ITO["vermillion"], "linestyle": ":", "marker": "D"},
    "sqil": {"color": OKABE_ITO["reddish purple"], "linestyle": (0, (3, 1, 1, 1)), "marker": "v"},
}
LABELS = {"maxentirl": "MaxEntIRL", "erb": "ERB", "erb+eqb": "ERB+EQB", "bc": "BC", "sqil": "SQIL"}
# The expert's level, the reference of every return plot: grey long dashes, no marker.
EXPERT_STYLE: dict[str, Any] = {"color": "#555555", "linestyle": (0, (6, 3)), "marker": None}
# Other lines of a figure (variants of one method, levels of a knob): the palette's colours but
# ERB+EQB's green (variants are drawn beside the paper's ERB+EQB), each with a line style and a
# marker of its own.
CYCLE_COLORS = tuple(c for c in OKABE_ITO.values() if c != OKABE_ITO["bluish green"])
CYCLE_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1)), (0, (3, 1, 1, 1, 1, 1)))
CYCLE_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")
MARKERS_PER_LINE = 10  # ``finish`` spaces a line's markers so, so long curves stay lines

# A figure is shown filling a column this wide (CSS pixels): a Voila or JupyterLab page on a
# 1280 x 720 screen. Text is at least MIN_TEXT_PX and lines at least MIN_LINE_PX there, whatever
# the figure's size in inches: the slider label beside it is 18 px (course.PANEL_CSS).
SHOWN_COLUMN_PX = 1100
MIN_TEXT_PX = 20.0
MIN_LINE_PX = 2.5


def method_key(method: str) -> str:
    """The key of ``METHOD_STYLES`` for a toy method ("erb") or a MuJoCo one
    ("maxentirl/erb+eqb [tag]", "fkl/none" -> "maxentirl"), or ``method`` itself."""
    name = method.split("[", 1)[0].strip()
    if "/" in name:
        name = name.split("/", 1)[1]
        name = "maxentirl" if name == "none" else name
    return name


def method_style(method: str) -> dict[str, Any]:
    """Plot keywords (colour, line style, marker) for ``method``; a method outside
    ``METHOD_STYLES`` gets the next free colour and style of the cycle."""
    key = method_key(method)
    if key in METHOD_STYLES:
        style = METHOD_STYLES[key]
    else:
        style = cycle_style(sum(map(ord, key)) % len(CYCLE_MARKERS) + len(METHOD_STYLES))
    return dict(style)


def cycle_style(k: int) -> dict[str, Any]:
    """The k-th line of a figure whose lines are not methods: a colour, a line style and a
    marker, each cycling on its own."""
    return {
        "color": CYCLE_COLORS[k % len(CYCLE_COLORS)],
        "linestyle": CYCLE_STYLES[k % len(CYCLE_STYLES)],
        "marker": CYCLE_MARKERS[k % len(CYCLE_MARKERS)],
    }


def floors(fig: Figure) -> tuple[float, float]:
    """(smallest text, thinnest line) in points for ``fig``, so that they are ``MIN_TEXT_PX``
    and ``MIN_LINE_PX`` when the figure is shown ``SHOWN_COLUMN_PX`` wide (1 pt = 1/72 in)."""
    inches_per_px = fig.get_figwidth() / SHOWN_COLUMN_PX
    return MIN_TEXT_PX * inches_per_px * 72, MIN_LINE_PX * inches_per_px * 72


def finish(fig: Figure) -> Figure:
    """Raise every text and line of ``fig`` to the floors of ``floors``, space the markers of
    each line (``MARKERS_PER_LINE``) and lay it out again (constrained layout, which makes room
    for the larger type)."""
    text_pt, line_pt = floors(fig)
    for ax in fig.axes:
        size = max(_tick_pt(ax), text_pt)
        ax.tick_params(labelsize=size)
        for line in ax.get_lines():
            if line.get_linestyle() not in ("None", "", " "):
                line.set_linewidth(max(line.get_linewidth(), line_pt))
                points = len(line.get_xdata())
                line.set_markevery(max(1, points // MARKERS_PER_LINE))
            line.set_markersize(max(line.get_markersize(), 2.5 * line_pt))
    for artist in fig.findobj(lambda a: isinstance(a, Text) and bool(a.get_text())):
        artist.set_fontsize(max(artist.get_fontsize(), text_pt))
    for legend in fig.findobj(Legend):
        for handle in legend.legend_handles:
            if isinstance(handle, Line2D) and handle.get_linestyle() not in ("None", "", " "):
                handle.set_linewidth(max(handle.get_linewidth(), line_pt))
    if fig.get_layout_engine() is None:
        fig.set_layout_engine("constrained")
    return fig


def _tick_pt(ax) -> float:
    labels = ax.xaxis.get_ticklabels() + ax.yaxis.get_ticklabels()
    return min((t.get_fontsize() for t in labels), default=0.0)


def readability(fig: Figure) -> dict[str, float | None]:
    """The smallest tick label, legend text and drawn line of a drawn figure, in points, and
    its width in inches (None for what the figure lacks), before the screen scales them."""
    ticks = [
        t.get_fontsize()
        for ax in fig.axes
        for t in ax.xaxis.get_ticklabels() + ax.yaxis.get_ticklabels()
        if t.get_visible() and t.get_text()
    ]
    legends = [t.get_fontsize() for legend in fig.findobj(Legend) for t in legend.get_texts()]
    lines = [
        line.get_linewidth()
        for ax in fig.axes
        for line in ax.get_lines()
        if line.get_visible() and line.get_linestyle() not in ("None", "", " ")
    ]
    return {
        "width_in": float(fig.get_figwidth()),
        "tick_pt": min(ticks, default=None),
        "legend_pt": min(legends, default=None),
        "line_pt": min(lines, default=None),
    }
