"""The lecture notebooks as slides: Voila with a reveal.js template, offline.

Voila runs the notebook in a kernel of its own, as it does for the course's lecture mode, so
every slider on a slide is live; its ``reveal`` template lays the cells out as reveal.js
slides. The project's template, ``course-slides`` (in ``share/jupyter``), serves reveal.js
4.6.1 from this server (vendored from the npm package ``reveal.js``, MIT licence) where
Voila's own points at a CDN, and leaves out FontAwesome, jQuery and require.js.

Where the slides break comes from the notebook itself, so no notebook carries slide metadata:
every Markdown cell starts a slide (one idea per cell), a cell that builds a slider panel
(``course.SliderPanel``) starts one of its own (one panel per slide), every other code cell
shows its output on the slide before it, and cells tagged ``remove-cell`` (the self-checks)
run but are not shown.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

import jupytext
import nbformat

from coursekit import NOTEBOOK_DIR, ROOT
from toytree.errors import UserError

TEMPLATE = "course-slides"
JUPYTER_PATH = ROOT / "share" / "jupyter"
PANEL_CALL = "course.SliderPanel("
HIDDEN_TAGS = {"remove-cell"}


def slide_type(cell: nbformat.NotebookNode) -> str:
    """reveal.js's place for a cell: ``slide`` (a new slide), ``-`` (on the slide before) or
    ``skip`` (run, not shown)."""
    if HIDDEN_TAGS & set(cell.metadata.get("tags", [])):
        return "skip"
    if cell.cell_type == "markdown" or PANEL_CALL in cell.source:
        return "slide"
    return "-"


def slide_notebook(name: str, source_dir: Path = NOTEBOOK_DIR) -> nbformat.NotebookNode:
    """The notebook ``name`` (from its jupytext source) with reveal.js slide metadata."""
    path = source_dir / f"{name}.py"
    if not path.is_file():
        raise UserError(f"no such notebook source: {path}")
    notebook = jupytext.read(path)
    for cell in notebook.cells:
        cell.metadata["slideshow"] = {"slide_type": slide_type(cell)}
    return notebook


def voila_command(target: Path, port: int, open_browser: bool = True) -> list[str]:
    """The Voila command line that serves ``target`` (a slide notebook or their folder)."""
    command = [
        sys.executable,
        "-m",
        "voila",
        str(target),
        f"--template={TEMPLATE}",
        f"--port={port}",
        "--Voila.ip=127.0.0.1",
    ]
    return command if open_browser else [*command, "--no-browser"]


def voila_env() -> dict[str, str]:
    """The environment Voila needs to find the ``course-slides`` template."""
    paths = [str(JUPYTER_PATH), *filter(None, [os.environ.get("JUPYTER_PATH")])]
    return dict(os.environ, JUPYTER_PATH=os.pathsep.join(paths))


def build(out: Path, names: Iterable[str], port: int = 8866) -> list[str]:
    """Write the slide notebooks into ``out``; returns the command that serves them (one
    notebook: its page; several: Voila's list of them)."""
    names = tuple(names)
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        nbformat.write(slide_notebook(name), out / f"{name}.ipynb")
    target = out / f"{names[0]}.ipynb" if len(names) == 1 else out
    return [f"JUPYTER_PATH={JUPYTER_PATH}", *voila_command(target, port)]


def serve(names: Iterable[str], port: int = 8866) -> None:
    """Build the slides into a temporary folder and serve them until Ctrl-C."""
    with tempfile.TemporaryDirectory(prefix="course-slides-") as out:
        command = build(Path(out), names, port)[1:]
        print(f"slides at http://127.0.0.1:{port}/ (Ctrl-C stops them)", flush=True)
        subprocess.run(command, env=voila_env(), check=False)
