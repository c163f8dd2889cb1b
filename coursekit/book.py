"""Building a course book, the instructor's (``book/``) or a student edition's (``DIR/book``),
with the command of ``book/README.md``: ``jupyter-book build BOOK --warningiserror``.

The one-page build that the book's PDF is printed from (``--builder singlehtml``) gets the
book's ``_config.yml`` with one addition: the MIME overrides that it gives the ``html`` builder
are given to ``singlehtml`` too. myst-nb matches them by builder name, so without it a slider
panel's output is its widget view, which no script draws offline, and the panel prints as an
empty box instead of the PNG of its first position.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

from toytree.errors import UserError


def require(book: Path) -> None:
    """Raise unless ``book`` holds a book's ``_config.yml`` and ``_toc.yml``."""
    if not (book / "_config.yml").is_file() or not (book / "_toc.yml").is_file():
        raise UserError(f"{book} is not a book: it needs a _config.yml and a _toc.yml")


def singlehtml_config(book: Path, out: Path) -> Path:
    """``book/_config.yml`` with its ``html`` MIME overrides also given to the ``singlehtml``
    builder, written into ``out/_build`` (``out`` may be the book itself)."""
    config = yaml.safe_load((book / "_config.yml").read_text())
    overrides = config["sphinx"]["config"]["nb_mime_priority_overrides"]
    overrides += [["singlehtml", *rest] for builder, *rest in overrides if builder == "html"]
    path = out / "_build" / "singlehtml-config.yml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def build(book: Path, out: Path, builder: str = "html") -> Path:
    """Build ``book`` into ``out/_build/BUILDER`` (every warning an error; ``COURSE_SMOKE=1`` in
    the environment executes the notebooks at the smoke size) and return the page the book
    opens with: the html builder's ``index.html``, the singlehtml builder's page of the toc's
    root, which holds the whole book (its ``index.html`` only redirects there)."""
    require(book)
    jupyter_book = Path(sys.executable).with_name("jupyter-book")
    command = [str(jupyter_book), "build", str(book), "--warningiserror", "--builder", builder]
    if builder == "singlehtml":
        command += ["--config", str(singlehtml_config(book, out))]
    done = subprocess.run(
        [*command, "--path-output", str(out)], capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        log = (done.stdout + done.stderr).strip().splitlines()
        raise UserError(f"the book in {book} did not build: {' | '.join(log[-6:])}")
    html = out / "_build" / builder
    if builder == "singlehtml":
        root = yaml.safe_load((book / "_toc.yml").read_text())["root"]
        return html / f"{root}.html"
    return html / "index.html"
