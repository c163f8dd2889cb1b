"""The course notebooks' runtime: the smoke switch, figure display and slider panels.

The notebooks in ``notebooks/`` only narrate and call the package, so every figure a student
sees comes from the package and is the one the tests check: the cached curves and their tables
are ``toytree.course_curves``, the drawings ``toytree.plots``, EQB's meta-policy objective
``toytree.meta_policy``. Matplotlib figures are rendered to PNG here (no inline backend needed),
which makes a redraw a plain, timeable function call.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import os
import struct
import time
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from toytree import style

SMOKE_ENV = "COURSE_SMOKE"


def repo_root() -> Path:
    """The repository's root folder (the package is installed editable from it)."""
    return Path(__file__).resolve().parents[1]


def smoke_mode() -> bool:
    """True when the environment variable COURSE_SMOKE is set to a non-empty value other than 0.

    The tests and the book's CI build set it to run every notebook at a tiny size.
    """
    return os.environ.get(SMOKE_ENV, "") not in ("", "0")


def sized(full: Any, smoke: Any) -> Any:
    """``full`` normally, ``smoke`` in smoke mode: one place per notebook knob that differs."""
    return smoke if smoke_mode() else full


# A figure inch is shown as this many CSS pixels at the reference layout (a panel figure,
# ``plots.PANEL_FIGSIZE``, is then 1200 pixels wide), and its PNG holds twice as many pixels, so
# it stays sharp when the figure fills a wider window or the browser zooms in. Every figure is
# shown 100% of its column wide: it grows with the window and with the zoom.
DISPLAY_DPI = 150
PNG_DPI = 2 * DISPLAY_DPI
# The PNG text chunk holding ``style.readability`` of the figure and PNG_DPI, read by the tests.
READABILITY_KEY = "course-readability"

# Larger slider text, a handle that stands out from its track, and a bordered caption table
# that wraps rather than being cut when the browser zooms in, for the back row of a lecture hall.
PANEL_CSS = """<style>
.course-slider-panel .widget-label, .course-slider-panel .widget-readout { font-size: 18px; }
.course-slider-panel .widget-slider .noUi-handle {
  background: #0072B2; border: 2px solid #000000; }
.course-slider-panel .widget-slider .noUi-target { background: #c8c8c8; border-color: #555555; }
.course-panel-caption .widget-html-content { white-space: normal; overflow-x: auto; }
.course-panel-caption table { border-collapse: collapse; margin-top: 4px; font-size: 16px;
  max-width: 100%; }
.course-panel-caption th, .course-panel-caption td { border: 1px solid #777; padding: 2px 8px;
  white-space: normal; }
.course-figure { width: 100%; height: auto; }
</style>"""


def figure_png(fig: Figure) -> bytes:
    """The figure in the shared style (``style.finish``) as PNG bytes at ``PNG_DPI``, with its
    ``style.readability`` in a text chunk (figures here are plain ``Figure`` objects, outside
    pyplot, so no backend is involved and nothing is left open)."""
    buffer = io.BytesIO()
    style.finish(fig).savefig(buffer, format="png", dpi=PNG_DPI)
    facts = json.dumps({**style.readability(fig), "dpi": PNG_DPI}).encode("latin-1")
    return with_text_chunk(buffer.getvalue(), READABILITY_KEY, facts)


def with_text_chunk(png: bytes, key: str, value: bytes) -> bytes:
    """``png`` with a tEXt chunk ``key``: ``value`` before its IEND chunk (PNG spec, 11.3.4.3);
    written after the figure is drawn, when its tick labels exist."""
    body = b"tEXt" + key.encode("latin-1") + b"\0" + value
    chunk = struct.pack(">I", len(body) - 4) + body + struct.pack(">I", zlib.crc32(body))
    iend = png.rindex(b"IEND") - 4
    return png[:iend] + chunk + png[iend:]


def png_html(png: bytes) -> str:
    """An ``img`` element showing ``png`` 100% of its column wide (``.course-figure``)."""
    data = base64.b64encode(png).decode("ascii")
    return f"<img class='course-figure' alt='figure' src='data:image/png;base64,{data}'/>"


class ShownFigure:
    """A figure as a notebook shows it: HTML that fills the column (JupyterLab, Voila and the
    book prefer it), and the PNG itself for every other reader."""

    def __init__(self, png: bytes) -> None:
        self.png = png

    def _repr_mimebundle_(self, **kwargs: Any) -> dict:
        return {
            "text/html": PANEL_CSS + png_html(self.png),
            "image/png": base64.b64encode(self.png).decode("ascii"),
        }


def show(fig: Figure) -> ShownFigure:
    """Display a figure in a notebook: the same PNG the book and tests see, filling the column."""
    return ShownFigure(figure_png(fig))


def paper_vs_toy(paper: str, toy: Sequence[str]) -> Any:
    """A bordered box for a notebook: what the paper says (``paper``), then what this toy
    measures (``toy``, one line each, computed by the caller from the committed results)."""
    from IPython.display import HTML

    lines = "".join(f"<li>{html.escape(line)}</li>" for line in toy)
    return HTML(
        "<div class='course-paper-vs-toy' style='border: 2px solid #b35900; border-radius: 6px;"
        " padding: 4px 12px; margin: 8px 0'><p><b>The paper vs this toy.</b> "
        f"<i>The paper:</i> {html.escape(paper)}</p><p><i>This toy:</i></p><ul>{lines}</ul></div>"
    )


def in_notebook_kernel() -> bool:
    """True inside a Jupyter kernel (JupyterLab, Voila, nbclient), False in a plain script."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    return getattr(get_ipython(), "kernel", None) is not None


def precompute(values: Sequence[Any], compute: Callable[[Any], Any]) -> None:
    """Run ``compute`` (a cached function) once for each slider position, with a progress bar,
    so that moving the slider later only plots.

    In a notebook the bar is a widget that is replaced by an empty output when it is done: a
    text bar would go to stderr, which JupyterLab shows as a pink box that looks like an error.
    """
    description = "precomputing slider positions"
    if not in_notebook_kernel():
        from tqdm import tqdm

        for value in tqdm(values, desc=description, leave=False):
            compute(value)
        return
    from IPython.display import display
    from tqdm.notebook import tqdm as notebook_tqdm

    bar = notebook_tqdm(values, desc=description, leave=False, display=False)
    handle = display(bar.container, display_id=True)
    for value in bar:
        compute(value)
    handle.update({"text/plain": ""}, raw=True)


Drawing = tuple[Figure, str]  # a figure and an HTML caption with the numbers behind it


class SliderPanel:
    """A slider, the figure it redraws and a caption, for a lecturer moving it on a projector.

    ``draw(value)`` returns a matplotlib figure and a caption (HTML); it should read cached
    results (``precompute`` fills the cache for every slider position first), so a redraw only
    plots. The slider uses ``continuous_update=False``: the figure is redrawn once, when the
    handle is released. Each redraw's wall time is appended to ``redraw_seconds``.

    Displayed in JupyterLab or Voila it is the live widget; anywhere without a widget manager
    (the book, GitHub) it shows a PNG of the figure at the slider's first value.
    """

    def __init__(self, slider: Any, draw: Callable[[Any], Drawing]) -> None:
        import ipywidgets as widgets  # imported here: the package itself does not need widgets

        self.slider = slider
        self.slider.continuous_update = False
        self.slider.style.description_width = "initial"  # the whole label, never "expert fra..."
        self.slider.layout.width = "min(100%, 900px)"
        self.draw = draw
        self.redraw_seconds: list[float] = []
        self.image = widgets.Image(format="png")
        self.image.layout.width = "100%"
        self.image.layout.height = "auto"
        self.image.add_class("course-figure")
        self.caption = widgets.HTML()
        self.caption.add_class("course-panel-caption")
        style = widgets.HTML(PANEL_CSS)
        self.widget = widgets.VBox([style, self.slider, self.image, self.caption])
        self.widget.add_class("course-slider-panel")
        self.slider.observe(self._on_change, names="value")
        self.redraw()

    def redraw(self) -> None:
        """Draw the figure for the slider's current value and show it."""
        start = time.perf_counter()
        fig, caption = self.draw(self.slider.value)
        self.image.value = figure_png(fig)
        self.caption.value = caption
        self.redraw_seconds.append(time.perf_counter() - start)

    def _on_change(self, change: dict) -> None:
        self.redraw()

    def _repr_mimebundle_(self, **kwargs: Any) -> dict:
        bundle = self.widget._repr_mimebundle_(**kwargs)
        png = base64.b64encode(self.image.value).decode("ascii")
        bundle["image/png"] = png
        bundle["text/html"] = (
            f"<div class='course-slider-panel-static'><p><em>A static picture of the slider's "
            f"starting position ({self.slider.description} = {self.slider.value}). To move "
            f"the slider, run this notebook: <code>jupyter lab notebooks/</code>.</em></p>"
            f"{PANEL_CSS}{png_html(self.image.value)}"
            f"<div class='course-panel-caption'>{self.caption.value}</div></div>"
        )
        return bundle


def slider_positions(slider: Any) -> list[Any]:
    """Every value a slider of the course can take (its options, or its log-scale steps)."""
    if hasattr(slider, "options"):
        return list(slider.options)
    return log_slider_positions(slider)


def log_slider_positions(slider: Any) -> list[float]:
    """Every value a FloatLogSlider can take, in the slider's own arithmetic."""
    n = int(round((slider.max - slider.min) / slider.step))
    return [snap_log(slider.base ** (slider.min + k * slider.step), slider) for k in range(n + 1)]


def snap_log(value: float, slider: Any) -> float:
    """The canonical value of a log-slider position, so that the browser's and Python's
    floating-point powers hit the same cache entry."""
    k = round((math.log(value, slider.base) - slider.min) / slider.step)
    return float(f"{slider.base ** (slider.min + k * slider.step):.6g}")
