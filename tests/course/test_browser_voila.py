"""The notebooks served by Voila on 127.0.0.1 (the course's lecture mode), in Debian's Chromium:
dragging notebook 3's eta_pi slider redraws the plot (a new image, and the caption's numbers for
the new eta_pi), and on a 1280 x 720 screen every slider panel shows its slider, its figure at
full sharpness and its caption at once."""

from __future__ import annotations

import contextlib
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import psutil
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError
from playwright.sync_api import sync_playwright

from tests.helpers.course_build import ROOT, launch_chromium
from toytree.voila_course import voila_command

PANEL = ".course-slider-panel"
CAPTION = f"{PANEL} .course-panel-caption .widget-html-content"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_listening(
    port: int, server: subprocess.Popen, log: Path, timeout: float = 60.0
) -> None:
    """Wait for the port to accept connections (a page request would start a kernel)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            pytest.fail(f"voila exited early:\n{log.read_text()[-3000:]}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.3)
    pytest.fail("voila did not start listening in time")


@dataclass
class VoilaServer:
    port: int
    process: subprocess.Popen
    log: Path

    def stacks(self) -> str:
        """Every thread's stack in Voila's kernels and then in Voila itself, from SIGABRT and
        PYTHONFAULTHANDLER (both write to the log), and the log's tail."""
        for kernel in psutil.Process(self.process.pid).children(recursive=True):
            with contextlib.suppress(psutil.Error):
                kernel.send_signal(signal.SIGABRT)
                kernel.wait(timeout=10)
        self.process.send_signal(signal.SIGABRT)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=10)
        return self.log.read_text()[-20000:]


@contextmanager
def voila_server(notebook: str, env: dict | None = None) -> Iterator[VoilaServer]:
    """``notebooks/NOTEBOOK`` served by Voila in smoke mode on a free port of 127.0.0.1, as
    ``python -m toytree.voila_course`` serves it (``env``: more environment variables)."""
    port = free_port()
    # The kernels get an IPython folder of their own with history in memory, as nbclient's
    # kernels have: no user profile runs in them and no SQLite history file is shared.
    ipython_dir = Path(tempfile.mkdtemp(prefix="voila-ipython-"))
    (ipython_dir / "profile_default").mkdir()
    (ipython_dir / "profile_default" / "ipython_kernel_config.py").write_text(
        'c.HistoryManager.hist_file = ":memory:"\n'
    )
    # A file, not a pipe: nobody reads a pipe while the page loads, and a full one would stall
    # Voila; the file also gives a failed test the server's side of the story.
    with tempfile.NamedTemporaryFile("w", prefix="voila-", suffix=".log", delete=False) as out:
        command, course_env = voila_command(
            [
                str(ROOT / "notebooks" / notebook),
                f"--port={port}",
                "--no-browser",
                "--Voila.ip=127.0.0.1",
            ]
        )
        process = subprocess.Popen(
            command,
            cwd=ROOT,
            env=dict(
                course_env,
                COURSE_SMOKE="1",
                IPYTHONDIR=str(ipython_dir),
                PYTHONFAULTHANDLER="1",
                **(env or {}),
            ),
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    server = VoilaServer(port, process, Path(out.name))  # the server holds its own descriptor
    try:
        wait_until_listening(port, process, server.log)
        yield server
    finally:
        if process.poll() is None:
            process.terminate()
            process.wait(timeout=30)
        server.log.unlink()
        shutil.rmtree(ipython_dir, ignore_errors=True)


# Seconds for a page to show its first slider panel: about 30 s here. Twice CI's first Voila page
# stopped at "Executing 1 of 26" for the whole 180 s while the five pages after it loaded, so a
# page that does not load is reported (with every thread's stack) and then tried once more on
# a fresh server; the test fails only if that one does not load either.
PAGE_TIMEOUT_S = (120, 180)


@contextmanager
def voila_page(
    notebook: str,
    viewport: dict | None = None,
    env: dict | None = None,
    requests: list | None = None,
) -> Iterator:
    """A Chromium page showing ``notebooks/NOTEBOOK`` served by Voila in smoke mode, once its
    first slider panel's image is there (``env``: for the server; ``requests``: a list that
    gets the URL of every request the page makes)."""
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        try:
            for attempt, timeout_s in enumerate(PAGE_TIMEOUT_S, start=1):
                with voila_server(notebook, env) as server:
                    page = browser.new_page(viewport=viewport)
                    if requests is not None:
                        page.on("request", lambda request: requests.append(request.url))
                    try:
                        page.goto(f"http://127.0.0.1:{server.port}/", timeout=timeout_s * 1000)
                        page.wait_for_selector(f"{PANEL} img", timeout=timeout_s * 1000)
                        page.wait_for_function(
                            f"() => document.querySelector('{PANEL} img').naturalWidth > 0"
                        )
                    except PlaywrightTimeoutError as error:
                        shown = page.evaluate("() => document.body.innerText.slice(0, 300)")
                        report = (
                            f"{notebook}, try {attempt}: {error.message}\n"
                            f"the page shows: {shown!r}\nvoila's log:\n{server.stacks()}"
                        )
                        if attempt == len(PAGE_TIMEOUT_S):
                            pytest.fail(report)
                        warnings.warn(report, stacklevel=1)
                        page.close()
                        continue
                    yield page
                    return
        finally:
            browser.close()


def test_moving_the_eta_slider_in_voila_redraws_the_plot():
    with voila_page("03_eqb.ipynb") as page:
        caption = page.locator(CAPTION)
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
            arg=[CAPTION, before_caption],
            timeout=30_000,
        )
        print(f"browser redraw after release: {time.monotonic() - start:.2f} s")

        assert page.locator(f"{PANEL} .widget-readout").inner_text().strip() == "1.0e-2"
        assert page.get_attribute(f"{PANEL} img", "src") != before_src
        page.wait_for_function(f"() => document.querySelector('{PANEL} img').naturalWidth > 0")
        assert "erb+eqb" in caption.inner_text()


# What a lecturer sees of each panel once it is scrolled to the top of a 1280 x 720 screen.
PANEL_GEOMETRY = """(panel) => {
    panel.scrollIntoView({block: "start"});
    const box = (el) => { const r = el.getBoundingClientRect();
        return {top: r.top, bottom: r.bottom, left: r.left, right: r.right}; };
    const img = panel.querySelector("img");
    const label = panel.querySelector(".widget-slider .widget-label");
    const cell = panel.querySelector(".course-panel-caption td");
    return {
        slider: box(panel.querySelector(".widget-slider")),
        image: box(img),
        caption: box(panel.querySelector(".course-panel-caption")),
        natural_width: img.naturalWidth,
        shown_width: img.clientWidth,
        label_text: label.innerText,
        label_cut: label.scrollWidth > label.clientWidth,
        cell_border: cell ? getComputedStyle(cell).borderTopWidth : null,
        stderr_outputs: document.querySelectorAll(
            "[data-mime-type='application/vnd.jupyter.stderr']").length,
    };
}"""
SLIDER_LABELS = {
    "01_irl_on_a_tree.ipynb": "iteration",
    "02_erb.ipynb": "expert fraction",
    "03_eqb.ipynb": "ηπ",  # η<sub>π</sub>, as the figure writes it
    "04_shaky_hands.ipynb": "shaky",
    "05_branching.ipynb": "branching",
}


@pytest.mark.parametrize("notebook", sorted(SLIDER_LABELS))
def test_each_panel_fits_a_720p_screen_sharp_and_whole(notebook):
    from toytree.course import PNG_DPI
    from toytree.plots import PANEL_FIGSIZE

    with voila_page(notebook, viewport={"width": 1280, "height": 720}) as page:
        panels = page.locator(PANEL)
        assert panels.count() >= 1
        for k in range(panels.count()):
            seen = panels.nth(k).evaluate(PANEL_GEOMETRY)
            for part in ("slider", "image", "caption"):
                box = seen[part]
                assert 0 <= box["top"] and box["bottom"] <= 720, (part, box)
                assert 0 <= box["left"] and box["right"] <= 1280, (part, box)
            # drawn at twice the reference size: two figure pixels per screen pixel at least
            assert seen["natural_width"] == round(PANEL_FIGSIZE[0] * PNG_DPI)
            assert seen["shown_width"] <= seen["natural_width"]
            assert seen["label_text"].strip() == SLIDER_LABELS[notebook]
            assert not seen["label_cut"]
            assert seen["cell_border"] not in (None, "0px")
            assert seen["stderr_outputs"] == 0
