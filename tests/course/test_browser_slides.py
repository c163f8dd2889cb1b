"""The slides (``python -m coursekit slides``) in Debian's Chromium: notebook 3 served by Voila
with the course-slides template at the smoke size has a slide of its own for its slider panel,
the slider on it is live (releasing it at the right end redraws the figure), and no request
leaves the machine."""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

from coursekit import slides
from tests.course.test_browser_voila import free_port, wait_until_listening
from tests.helpers.course_build import launch_chromium

PANEL = ".course-slider-panel"
# Voila runs the whole notebook before it sends the page: about 30 s on an idle 2-core machine.
LOAD_TIMEOUT_MS = 600_000


def test_notebook_3_has_a_live_slider_on_a_slide_of_its_own_and_stays_offline():
    port = free_port()
    out = Path(tempfile.mkdtemp(prefix="course-slides-"))
    command = slides.build(out, ["03_eqb"], port)[1:] + ["--no-browser"]
    log = out / "voila.log"
    with log.open("w") as sink:
        server = subprocess.Popen(
            command,
            env=dict(slides.voila_env(), COURSE_SMOKE="1"),
            stdout=sink,
            stderr=subprocess.STDOUT,
        )
    try:
        wait_until_listening(port, server, log, timeout=300)
        with sync_playwright() as playwright:
            browser = launch_chromium(playwright)
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            requests: list[str] = []
            page.on("request", lambda request: requests.append(request.url))
            page.goto(f"http://127.0.0.1:{port}/", timeout=LOAD_TIMEOUT_MS)
            page.wait_for_selector(
                f"{PANEL} .noUi-handle", state="attached", timeout=LOAD_TIMEOUT_MS
            )
            page.wait_for_function("() => window.Reveal && Reveal.isReady()")

            sections = page.locator(".reveal .slides > section")
            with_panel = [
                k for k in range(sections.count()) if sections.nth(k).locator(PANEL).count()
            ]
            assert len(with_panel) == 1
            slide = sections.nth(with_panel[0])
            # the panel's cell opens its slide: no Markdown cell shares it
            assert slide.locator(".jp-MarkdownCell").count() == 0
            assert sections.count() >= 8  # one per Markdown cell, and the panel's

            page.evaluate(f"Reveal.slide({with_panel[0]})")
            page.wait_for_function(
                "(k) => Reveal.getIndices().h === k && "
                "document.querySelector('.reveal .slides > section.present .noUi-handle')",
                arg=with_panel[0],
            )
            handle = page.locator(f"section.present {PANEL} .noUi-handle").bounding_box()
            track = page.locator(f"section.present {PANEL} .noUi-base").bounding_box()
            assert 0 <= handle["y"] and handle["y"] + handle["height"] <= 720, handle
            caption = page.locator(f"section.present {PANEL} .course-panel-caption").bounding_box()
            assert caption["y"] + caption["height"] <= 720, caption  # slider, figure and caption
            before = page.get_attribute(f"section.present {PANEL} img", "src")
            y = handle["y"] + handle["height"] / 2
            page.mouse.move(handle["x"] + handle["width"] / 2, y)
            page.mouse.down()
            page.mouse.move(track["x"] + track["width"] + 20, y, steps=10)
            page.mouse.up()
            page.wait_for_function(
                "(old) => document.querySelector("
                "'section.present .course-slider-panel img').src !== old",
                arg=before,
                timeout=60_000,
            )
            readout = page.locator(f"section.present {PANEL} .widget-readout").inner_text()
            assert readout.strip() == "1.0e-2"

            local = f"http://127.0.0.1:{port}/"
            outside = [u for u in requests if not u.startswith((local, "data:", "blob:"))]
            assert outside == []
            assert any("/voila/static/reveal.js/dist/reveal.js" in u for u in requests)
            browser.close()
    finally:
        server.terminate()
        server.wait(timeout=30)
