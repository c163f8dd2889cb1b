"""Notebook 3 served by Voila on 127.0.0.1, in Debian's Chromium: dragging the eta_pi slider
redraws the plot (a new image, and the caption's numbers for the new eta_pi)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import pytest
from course_build import ROOT, launch_chromium
from playwright.sync_api import sync_playwright

PANEL = ".course-slider-panel"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_listening(port: int, server: subprocess.Popen, timeout: float = 60.0) -> None:
    """Wait for the port to accept connections (a page request would start a kernel)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            pytest.fail(f"voila exited early:\n{server.stdout.read()[-3000:]}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.3)
    pytest.fail("voila did not start listening in time")


def test_moving_the_eta_slider_in_voila_redraws_the_plot():
    port = free_port()
    url = f"http://127.0.0.1:{port}/"
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "voila",
            str(ROOT / "notebooks" / "03_eqb.ipynb"),
            f"--port={port}",
            "--no-browser",
            "--Voila.ip=127.0.0.1",
        ],
        cwd=ROOT,
        env=dict(os.environ, COURSE_SMOKE="1"),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        wait_until_listening(port, server)
        with sync_playwright() as playwright:
            browser = launch_chromium(playwright)
            page = browser.new_page()
            page.goto(url, timeout=180_000)
            page.wait_for_selector(f"{PANEL} img", timeout=180_000)
            caption = page.locator(f"{PANEL} .widget-html-content")
            before_src = page.get_attribute(f"{PANEL} img", "src")
            before_caption = caption.inner_text()
            assert page.locator(f"{PANEL} .widget-readout").inner_text().strip() == "1.0e-4"

            # drag the handle to the right end of the track, as a lecturer would
            page.locator(f"{PANEL} .noUi-handle").scroll_into_view_if_needed()
            handle = page.locator(f"{PANEL} .noUi-handle").bounding_box()
            track = page.locator(f"{PANEL} .noUi-base").bounding_box()
            y = handle["y"] + handle["height"] / 2
            page.mouse.move(handle["x"] + handle["width"] / 2, y)
            page.mouse.down()
            page.mouse.move(track["x"] + track["width"] + 20, y, steps=10)
            start = time.monotonic()
            page.mouse.up()
            page.wait_for_function(
                "([sel, old]) => document.querySelector(sel).innerText !== old",
                arg=[f"{PANEL} .widget-html-content", before_caption],
                timeout=30_000,
            )
            print(f"browser redraw after release: {time.monotonic() - start:.2f} s")

            assert page.locator(f"{PANEL} .widget-readout").inner_text().strip() == "1.0e-2"
            assert page.get_attribute(f"{PANEL} img", "src") != before_src
            page.wait_for_function(f"() => document.querySelector('{PANEL} img').naturalWidth > 0")
            assert "erb+eqb" in caption.inner_text()
            browser.close()
    finally:
        server.terminate()
        server.wait(timeout=30)
