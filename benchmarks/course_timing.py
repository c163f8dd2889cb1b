"""How long each course notebook takes top to bottom, and how long its sliders take to redraw.

    python benchmarks/course_timing.py [--smoke] [NAME ...]

Runs each notebook (jupytext source in notebooks/) in a fresh kernel at full size (``--smoke``:
COURSE_SMOKE=1), then moves every slider panel through all of its positions and prints the
wall time of the run and the median and slowest redraw. The targets are 120 s per notebook and
0.5 s per redraw; this script reports, it does not assert.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
MARKER = "COURSE-TIMING "
# Appended to each notebook: sweep every slider panel over all its positions, report the times.
SWEEP = f"""
import json, statistics
from toytree import course
_times = {{}}
for _name, _panel in list(globals().items()):
    if isinstance(_panel, course.SliderPanel) and not _name.startswith("_"):
        _panel.redraw_seconds.clear()
        for _value in course.slider_positions(_panel.slider):
            if _value != _panel.slider.value:
                _panel.slider.value = _value
        _times[_name] = list(_panel.redraw_seconds)
print({MARKER!r} + json.dumps(_times))
"""


def time_notebook(name: str, smoke: bool) -> tuple[float, dict[str, list[float]]]:
    notebook = jupytext.read(NOTEBOOKS / f"{name}.py")
    os.environ["COURSE_SMOKE"] = "1" if smoke else "0"
    client = NotebookClient(
        notebook,
        timeout=900,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    start = time.perf_counter()  # the kernel's start counts: a student waits for it too
    with client.setup_kernel():
        for index, cell in enumerate(notebook.cells):
            client.execute_cell(cell, index)
        elapsed = time.perf_counter() - start
        sweep = nbformat.v4.new_code_cell(SWEEP)
        notebook.cells.append(sweep)
        client.execute_cell(sweep, len(notebook.cells) - 1)
    text = "".join(out.get("text", "") for out in sweep.outputs)
    return elapsed, json.loads(text.split(MARKER, 1)[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="run at smoke size")
    parser.add_argument("names", nargs="*", help="notebook names (default: all)")
    args = parser.parse_args()
    names = args.names or sorted(p.stem for p in NOTEBOOKS.glob("0*.py"))
    print(f"{'notebook':20s} {'full run':>9s}  slider redraws: median / slowest, all positions")
    for name in names:
        elapsed, panels = time_notebook(name, args.smoke)
        redraws = (
            "; ".join(
                f"{panel}: {len(t)} redraws, {sorted(t)[len(t) // 2]:.3f} / {max(t):.3f} s"
                for panel, t in panels.items()
                if t
            )
            or "no slider"
        )
        print(f"{name:20s} {elapsed:8.1f}s  {redraws}", flush=True)


if __name__ == "__main__":
    main()
