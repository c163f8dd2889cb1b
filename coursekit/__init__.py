"""Course tools: build the student edition of the notebooks, present them as slides, print
their handouts.

These build *from* the course (the notebooks, the book) and need the Jupyter stack and
Chromium; the packages ``toytree`` and ``mujoco_exp`` do not, which is why the tools live in a
package of their own. Run them from the repository root: ``python -m coursekit --help``.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
BOOK_DIR = ROOT / "book"

# The seven notebooks, in the book's order; the first six are taught in the lecture
# (book/lecture.md), the seventh is read after class.
NOTEBOOKS = (
    "01_irl_on_a_tree",
    "02_erb",
    "03_eqb",
    "04_shaky_hands",
    "05_branching",
    "06_mujoco",
    "07_paper_reproduced",
)
LECTURE_NOTEBOOKS = NOTEBOOKS[:6]
