"""The course notebooks' runtime: the smoke switch, figure display and slider panels.

The notebooks in ``notebooks/`` only narrate and call the package, so every figure a student
sees comes from the package and is the one the tests check: the cached curves and their tables
are ``toytree.course_curves``, the drawings ``toytree.plots``, EQB's meta-policy objective
``toytree.meta_policy``. Matplotlib figures are rendered to PNG here (no inline backend needed),
which makes a redraw a plain, timeable function call.
"""

from __future__ import annotations

import base64
import io
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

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


def figure_png(fig: Figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes (figures here are plain ``Figure`` objects, outside pyplot, so
    no backend is involved and nothing is left open)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)  # fixed margins: a tight bbox doubles the time
    return buffer.getvalue()


def show(fig: Figure) -> Any:
    """Display a figure as a PNG in a notebook (the same picture the book and tests see)."""
    from IPython.display import Image

    return Image(figure_png(fig))


def precompute(values: Sequence[Any], compute: Callable[[Any], Any]) -> None:
    """Run ``compute`` (a cached function) once for each slider position, with a progress bar,
    so that moving the slider later only plots."""
    from tqdm import tqdm  # the text bar: it goes to stderr, which the book leaves out

    for value in tqdm(values, desc="precomputing slider positions", leave=False):
        compute(value)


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
        self.draw = draw
        self.redraw_seconds: list[float] = []
        self.image = widgets.Image(format="png")
        self.caption = widgets.HTML()
        self.widget = widgets.VBox([self.slider, self.image, self.caption])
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
            f"<img alt='figure' src='data:image/png;base64,{png}'/>{self.caption.value}</div>"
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
