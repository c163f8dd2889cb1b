"""Seconds from opening a course notebook in Voila to its first slider figure, per notebook.

    python benchmarks/voila_first_figure.py [--smoke] [--cache DIR] [--wait S] [NAME ...]

Serves each notebook as ``python -m toytree.voila_course`` does (the course template, a
preheated kernel), opens it in Debian's Chromium at 1280 x 720 and prints the seconds from the
request to the first slider panel's image for three openings on one server: ``start``, as soon
as the server answers (the preheated run has just begun; the page shows cells as they finish);
``reload``, a second page right after the first (the next kernel is being preheated);
``ready``, a third page ``--wait`` seconds later (default 90), once that run is done.
``--cache DIR`` uses DIR as the curve cache (``toytree.course_curves``, $COURSE_CACHE), for
example an empty folder to time a first run; otherwise the first notebook run fills the usual
one. The target is 5 s for every opening once the cache is filled; this script reports, it does
not assert.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

from toytree.voila_course import voila_command

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
FIRST_FIGURE = "() => { const i = document.querySelector('.course-slider-panel img');"
FIRST_FIGURE += " return i !== null && i.naturalWidth > 0; }"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def figure_seconds(page, port: int) -> float:
    """Open the served notebook in ``page``; seconds until its first slider figure is drawn."""
    start = time.perf_counter()
    page.goto(f"http://127.0.0.1:{port}/", timeout=600_000)
    page.wait_for_function(FIRST_FIGURE, timeout=600_000, polling=50)
    return time.perf_counter() - start


def opening_seconds(browser, notebook: str, env: dict[str, str], wait: float) -> list[float]:
    """Serve ``notebooks/NOTEBOOK`` with a fresh Voila; the start, reload and ready openings."""
    port = free_port()
    with tempfile.TemporaryFile("w+") as log:
        command, server_env = voila_command(
            [f"notebooks/{notebook}", f"--port={port}", "--no-browser", "--Voila.ip=127.0.0.1"]
        )
        server = subprocess.Popen(
            command,
            cwd=ROOT,
            env={**server_env, **env},
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            while socket.socket().connect_ex(("127.0.0.1", port)) != 0:
                if server.poll() is not None:
                    log.seek(0)
                    raise SystemExit(f"voila exited:\n{log.read()[-2000:]}")
                time.sleep(0.2)
            viewport = {"width": 1280, "height": 720}
            pages = [browser.new_page(viewport=viewport) for _ in range(3)]
            times = [figure_seconds(pages[0], port), figure_seconds(pages[1], port)]
            time.sleep(wait)
            times.append(figure_seconds(pages[2], port))
            for page in pages:
                page.close()
            return times
        finally:
            server.terminate()
            server.wait(timeout=30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="run at smoke size")
    parser.add_argument("--cache", help="the curve cache's folder (default: the usual one)")
    parser.add_argument("--wait", type=float, default=90.0, help="seconds before the third opening")
    parser.add_argument("names", nargs="*", help="notebooks, e.g. 03_eqb (default: 01-05)")
    args = parser.parse_args()
    names = args.names or [p.stem for p in sorted(ROOT.glob("notebooks/0[1-5]_*.py"))]
    env = dict(os.environ, COURSE_SMOKE="1" if args.smoke else "0")
    if args.cache:
        env["COURSE_CACHE"] = str(Path(args.cache).resolve())
    print(f"{'notebook':20s}  seconds to the first slider figure: start  reload  ready")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=CHROMIUM, args=["--no-sandbox", "--headless", "--disable-gpu"]
        )
        for name in names:
            times = opening_seconds(browser, f"{name}.ipynb", env, args.wait)
            print(f"{name:20s} " + " ".join(f"{t:6.1f}" for t in times), flush=True)
        browser.close()


if __name__ == "__main__":
    main()
