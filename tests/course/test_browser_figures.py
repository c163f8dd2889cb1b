"""Figures for the back row, measured in Chromium as a lecture room sees them: at 1280 x 720 and
1920 x 1080, the tick labels and legends of every slider figure are at least 12 pt and at least
the slider label's size, its lines at least 2 px, the figure grows with the window, a browser
zoom of 150% cuts no caption, the slider handle stands out, the self-check cells are hidden, no
request leaves the machine, and a figure shown again comes from the curve cache.

A PNG's shown sizes are computed from what it says of itself (``course.READABILITY_KEY``: the
smallest tick label, legend and line in points, and its dpi) and its displayed width:
shown px = points * dpi / 72 * displayed width / natural width; 1 pt = 4/3 CSS px.
"""

from __future__ import annotations

import base64
import json
import zlib

import numpy as np
import pytest
from matplotlib.figure import Figure
from playwright.sync_api import sync_playwright

from tests.course.test_browser_voila import CAPTION, PANEL, voila_page
from tests.helpers.course_build import launch_chromium
from toytree import course, style

SCREENS = ({"width": 1280, "height": 720}, {"width": 1920, "height": 1080})
ZOOMED = {"width": 853, "height": 480}  # 1280 x 720 at 150%, in CSS pixels
MIN_PT = 12.0
MIN_LINE_PX = 2.0
PX_PER_PT = 96 / 72

# The shown box of each figure and its PNG's bytes (base64), for every figure in ``selector``.
SHOWN = """async (selector) => {
    const out = [];
    for (const img of document.querySelectorAll(selector)) {
        const bytes = new Uint8Array(await (await fetch(img.src)).arrayBuffer());
        let text = "";
        for (let i = 0; i < bytes.length; i += 8192) {
            text += String.fromCharCode(...bytes.subarray(i, i + 8192));
        }
        const box = img.getBoundingClientRect();
        out.push({png: btoa(text), shown_width: box.width, natural_width: img.naturalWidth,
                  right: box.right});
    }
    return out;
}"""
LABEL_PX = """(panel) => parseFloat(getComputedStyle(
    panel.querySelector('.widget-slider .widget-label')).fontSize)"""
HANDLE = """(panel) => { const h = panel.querySelector('.noUi-handle');
    const s = getComputedStyle(h); return {background: s.backgroundColor,
    border: s.borderTopWidth}; }"""
CAPTION_CUT = """(caption) => { const box = caption.getBoundingClientRect();
    return {scroll: caption.scrollWidth, client: caption.clientWidth, right: box.right,
            viewport: document.documentElement.clientWidth}; }"""


def readability(png: bytes) -> dict:
    """The ``course.READABILITY_KEY`` text chunk of a PNG."""
    at = 8
    while at < len(png):
        length = int.from_bytes(png[at : at + 4], "big")
        kind, data = png[at + 4 : at + 8], png[at + 8 : at + 8 + length]
        if kind == b"tEXt" and data.startswith(course.READABILITY_KEY.encode() + b"\0"):
            assert zlib.crc32(kind + data) == int.from_bytes(png[at + 8 + length :][:4], "big")
            return json.loads(data.split(b"\0", 1)[1])
        at += 12 + length
    raise AssertionError("the PNG does not say how large its text is")


def shown_sizes(figure: dict) -> dict:
    """Tick labels and legends in shown points, lines in shown CSS pixels."""
    facts = readability(base64.b64decode(figure["png"]))
    px_per_pt = facts["dpi"] / 72 * figure["shown_width"] / figure["natural_width"]
    sizes = {
        part: facts[f"{part}_pt"] * px_per_pt / PX_PER_PT
        for part in ("tick", "legend")
        if facts[f"{part}_pt"] is not None
    }
    if facts["line_pt"] is not None:
        sizes["line_px"] = facts["line_pt"] * px_per_pt
    return sizes


def problems(sizes: dict, label_px: float) -> list[str]:
    """What a back row cannot read: type under 12 pt or under the slider label, thin lines."""
    found = [
        f"{part} {pt:.1f} pt"
        for part, pt in sizes.items()
        if part != "line_px" and (pt < MIN_PT or pt * PX_PER_PT < label_px)
    ]
    if sizes.get("line_px", MIN_LINE_PX) < MIN_LINE_PX:
        found.append(f"line {sizes['line_px']:.1f} px")
    return found


def static_page(browser, png: bytes, viewport: dict):
    """``png`` shown as the course shows a figure (``course.png_html``) on a bare page."""
    page = browser.new_page(viewport=viewport)
    page.set_content(course.PANEL_CSS + course.png_html(png))
    page.wait_for_function("() => document.querySelector('img').naturalWidth > 0")
    return page


@pytest.mark.parametrize("legend_pt", [4.0, None])
def test_the_check_flags_a_small_legend(legend_pt):
    """The measurement can fail: a figure written without the style's floors and a 4-pt legend
    is flagged; the same figure through ``course.figure_png`` is not."""
    fig = Figure(figsize=(8, 3.1))
    ax = fig.subplots()
    ax.plot(np.arange(10), lw=3, label="ERB", **style.method_style("erb"))
    if legend_pt is None:
        ax.legend()
        png = course.figure_png(fig)
    else:
        ax.legend(fontsize=legend_pt)
        ax.tick_params(labelsize=14)
        fig.canvas.draw()  # the tick labels exist once drawn, as after savefig
        facts = json.dumps({**style.readability(fig), "dpi": 150}).encode()
        png = course.with_text_chunk(_png(fig, 150), course.READABILITY_KEY, facts)
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        try:
            page = static_page(browser, png, SCREENS[0])
            found = problems(shown_sizes(page.evaluate(SHOWN, "img")[0]), label_px=18.0)
        finally:
            browser.close()
    if legend_pt is None:
        assert found == []
    else:
        assert [f.split()[0] for f in found] == ["legend"], found


def _png(fig: Figure, dpi: int) -> bytes:
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


NOTEBOOKS = ["01_irl_on_a_tree", "02_erb", "03_eqb", "04_shaky_hands", "05_branching"]


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_slider_figures_are_readable_grow_and_keep_their_caption(notebook, capsys):
    requests: list[str] = []
    with voila_page(f"{notebook}.ipynb", viewport=SCREENS[0], requests=requests) as page:
        panel = page.locator(PANEL).first
        widths = []
        for screen in SCREENS:
            page.set_viewport_size(screen)
            page.wait_for_timeout(300)  # one layout pass
            figure = page.evaluate(SHOWN, f"{PANEL} img")[0]
            sizes = shown_sizes(figure)
            label_px = panel.evaluate(LABEL_PX)
            with capsys.disabled():
                print(
                    f"\n{notebook} at {screen['width']}x{screen['height']}: figure "
                    f"{figure['shown_width']:.0f} px wide (PNG {figure['natural_width']} px), "
                    + ", ".join(f"{k} {v:.1f}" for k, v in sizes.items())
                    + f" (pt; line px), slider label {label_px:.0f} px"
                )
            assert problems(sizes, label_px) == [], (screen, sizes)
            # twice the pixels at 1280 x 720 (the panel fills about 1250 of them), more than
            # one per screen pixel at 1920 x 1080: sharp, not enlarged
            sharpness = 1.9 if screen is SCREENS[0] else 1.0
            assert figure["natural_width"] >= sharpness * figure["shown_width"]
            widths.append(figure["shown_width"])
        assert widths[1] > 1.4 * widths[0]  # the figure grows with the window

        page.set_viewport_size(ZOOMED)
        page.wait_for_timeout(300)
        caption = page.locator(CAPTION).first
        caption.scroll_into_view_if_needed()
        seen = caption.evaluate(CAPTION_CUT)
        assert seen["scroll"] <= seen["client"] + 1 and seen["right"] <= seen["viewport"], seen

        handle = panel.evaluate(HANDLE)
        assert handle["background"] not in ("rgb(255, 255, 255)", "rgba(0, 0, 0, 0)"), handle
        assert handle["border"] != "0px"
        hidden = page.evaluate(
            "() => [...document.querySelectorAll('.celltag_remove-cell')]"
            ".map(c => c.offsetParent === null)"
        )
        assert all(hidden)
        assert len(hidden) == (0 if notebook == "01_irl_on_a_tree" else 1)
    far = [u for u in requests if not u.startswith(("http://127.0.0.1", "data:", "blob:"))]
    assert requests and far == []


def test_a_notebook_opened_again_shows_its_figure_from_the_cache(tmp_path):
    """Notebook 3 opened twice on one cache folder: the first opening fills it; every entry is
    then replaced by a constant curve of 1.2345, and the second opening's first figure shows
    it (final return 1.23 +- 0.00 for each method): that figure was read, not computed."""
    env = {"COURSE_CACHE": str(tmp_path)}
    with voila_page("03_eqb.ipynb", env=env) as page:
        assert "erb+eqb" in page.locator(CAPTION).first.inner_text()
    entries = sorted(tmp_path.glob("*.npy"))
    assert len(entries) >= 3
    for entry in entries:
        np.save(entry, np.full_like(np.load(entry), 1.2345))
    with voila_page("03_eqb.ipynb", env=env) as page:
        caption = page.locator(CAPTION).first.inner_text()
    for method in ("maxentirl", "erb", "erb+eqb"):
        row = next(line for line in caption.splitlines() if line.startswith(method + "\t"))
        assert "1.23 ± 0.00" in row, caption
