"""Shared by the course tests: the book's pages, the book built once per test session, and
Chromium.

``tests/course/test_book.py`` and ``tests/course/test_browser_*.py`` import it, and the build is
memoised so the session builds the book once.
"""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--headless",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def chapter_pages() -> list[str]:
    """The book's pages, as ``_toc.yml`` lists them: the root first, then every chapter."""
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    return [toc["root"]] + [chapter["file"] for chapter in toc["chapters"]]


@functools.lru_cache(maxsize=1)
def build_book() -> tuple[subprocess.CompletedProcess, Path]:
    """Build the book in smoke mode into a temporary folder (the documented command, plus
    ``--path-output`` so a student's own ``book/_build`` is left alone). Returns the finished
    process and the HTML folder."""
    out = Path(tempfile.mkdtemp(prefix="course-book-"))
    atexit.register(shutil.rmtree, out, ignore_errors=True)
    env = dict(os.environ, COURSE_SMOKE="1")
    jupyter_book = Path(sys.executable).with_name("jupyter-book")
    process = subprocess.run(
        [
            str(jupyter_book),
            "build",
            str(ROOT / "book"),
            "--warningiserror",
            "--path-output",
            str(out),
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    return process, out / "_build" / "html"


def built_book_html() -> Path:
    """The HTML folder of a successful build; the calling test fails with the build's log if not."""
    process, html = build_book()
    if process.returncode != 0:
        pytest.fail("book build failed:\n" + (process.stdout + process.stderr)[-6000:])
    return html


def launch_chromium(playwright):
    """Debian's Chromium through Playwright; skips the test only if Chromium is not installed."""
    if not CHROMIUM.exists():
        pytest.skip("Debian's chromium is not installed (run .ci/course-setup)")
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
