"""The student edition: the instructor's notebooks without their solutions, hints kept,
outputs cleared, and a copy of the book's sources that builds from them.

How a notebook marks what a student must not get (``notebooks/README.md`` says it too):

- a worked solution is a ``<details><summary>Solution</summary>`` ... ``</details>`` block in
  a Markdown cell (every "Try this" item has one, beside its ``Hint`` block);
- a whole cell that is a solution carries the cell tag ``solution``;
- the paragraph of a "Try this" cell that starts with ``Each item has a hint and a worked
  solution`` speaks of the solutions; the student edition says instead where they are.

The build refuses, with the notebook and cell named, any ``<details>`` block that is neither a
Hint nor a Solution, and any "Try this" cell that still says "solution" once its marked parts
are gone: an unmarked solution stops the build instead of reaching a student.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import jupytext
import nbformat

from coursekit import BOOK_DIR, NOTEBOOK_DIR, NOTEBOOKS
from toytree.errors import UserError

SOLUTION_TAG = "solution"
SOLUTION_OPEN = "<details><summary>Solution</summary>"
HINT_OPEN = "<details><summary>Hint</summary>"
DETAILS = re.compile(r"<details>\s*<summary>(.*?)</summary>(.*?)</details>", re.DOTALL)
INSTRUCTOR_NOTE = re.compile(
    r"^Each item has a hint and a worked solution\b.*?(?:\n\n|\Z)", re.M | re.S
)
STUDENT_NOTE = (
    "Each item has a hint; open it after you have tried. The worked answers are in the\n"
    "instructor's edition of the course.\n\n"
)
TRY_THIS = re.compile(r"^## Try this$", re.MULTILINE)
# The student's lecture page keeps the plan's table of questions, not the answers to look for.
LECTURE_KEPT = ("# ", "## The plan at a glance")
LECTURE_NOTE = (
    "The segment-by-segment plan, with what to look for in the room's answers, is in the "
    "instructor's edition of the course.\n"
)


@dataclass(frozen=True)
class Removed:
    """What the student edition of one notebook left out."""

    solutions: list[str]  # the text of every solution block and solution-tagged cell
    hints: int  # hint blocks kept


def strip_cell(source: str, where: str) -> tuple[str, list[str], int]:
    """A Markdown cell without its Solution blocks; returns the new text, the removed
    solutions and the number of hints kept. ``where`` names the cell in error messages."""
    solutions, hints = [], 0
    if source.count("<details") != len(DETAILS.findall(source)):
        raise UserError(f"{where}: a <details> block without <summary>TITLE</summary> or its end")
    for match in DETAILS.finditer(source):
        title, body = match.group(1).strip(), match.group(2)
        if "<details>" in body:
            raise UserError(f"{where}: a <details> block inside another; close the first one")
        if title == "Hint":
            hints += 1
        elif title == "Solution":
            solutions.append(body)
        else:
            raise UserError(
                f"{where}: a <details> block titled {title!r} is neither a Hint nor a Solution"
            )
    text = DETAILS.sub(lambda m: "" if m.group(1).strip() == "Solution" else m.group(0), source)
    if TRY_THIS.search(text):
        text = INSTRUCTOR_NOTE.sub(STUDENT_NOTE, text)
        if re.search(r"\bsolutions?\b", text, flags=re.IGNORECASE):
            raise UserError(
                f"{where}: a 'Try this' cell says 'solution' outside a marked Solution block"
                " (mark it: <details><summary>Solution</summary> ... </details>)"
            )
    if solutions:  # a removed block leaves its blank lines behind
        text = re.sub(r"\n[ \t]*(?:\n[ \t]*)+\n", "\n\n", text)
    return text, solutions, hints


def student_notebook(notebook: nbformat.NotebookNode, name: str) -> Removed:
    """Turn ``notebook`` (read with jupytext) into its student edition in place."""
    cells, solutions, hints = [], [], 0
    for index, cell in enumerate(notebook.cells):
        where = f"notebooks/{name}.py, cell {index + 1}"
        if SOLUTION_TAG in cell.metadata.get("tags", []):
            solutions.append(cell.source)
            continue
        if cell.cell_type == "markdown":
            cell.source, removed, kept = strip_cell(cell.source, where)
            solutions += removed
            hints += kept
        elif cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        cells.append(cell)
    notebook.cells = cells
    return Removed(solutions, hints)


def flat(text: str) -> str:
    return " ".join(text.split())


def leaked(removed: Removed, instructor: str, student: str) -> list[str]:
    """The lines of the removed solutions that are in ``student`` although the instructor's
    notebook has them nowhere but in its solutions (a line that a hint or a code cell shares
    with a solution is not a leak). Lines shorter than 30 characters are not a solution's own
    words; whitespace is collapsed, so Markdown and jupytext's ``# `` prefixes compare alike."""
    public = instructor
    for solution in removed.solutions:
        public = public.replace(solution, "")
    public, student = flat(public), flat(student)
    lines = {flat(line) for solution in removed.solutions for line in solution.splitlines()}
    return sorted(
        line for line in lines if len(line) >= 30 and line not in public and line in student
    )


def student_lecture(text: str) -> str:
    """The lecture plan's title, its opening paragraph and its table of questions."""
    sections = re.split(r"^(?=## )", text, flags=re.MULTILINE)
    kept = [s for s in sections if s.startswith(LECTURE_KEPT)]
    return "\n".join(s.rstrip() + "\n" for s in kept) + "\n" + LECTURE_NOTE


def write_book(out: Path) -> None:
    """``out/book``: the book's sources, its ``notebooks`` link pointing at the student
    notebooks beside it and the lecture page cut to its questions."""
    book = out / "book"
    book.mkdir()
    for source in sorted(BOOK_DIR.iterdir()):
        if source.name in ("_build", "notebooks", "README.md"):
            continue
        if source.is_dir():
            shutil.copytree(source, book / source.name)
        elif source.name == "lecture.md":
            (book / source.name).write_text(student_lecture(source.read_text()))
        else:
            shutil.copy2(source, book / source.name)
    (book / "notebooks").symlink_to(Path("..") / "notebooks", target_is_directory=True)


def build(out: Path, names: tuple[str, ...] = NOTEBOOKS, source_dir: Path = NOTEBOOK_DIR) -> dict:
    """Write the student edition into ``out`` (which must not exist or be empty): the
    notebooks (``.ipynb`` and their jupytext ``.py``) in ``out/notebooks``, and the book in
    ``out/book``. Checks the result and returns ``{name: Removed}``."""
    if out.exists() and any(out.iterdir()):
        raise UserError(f"{out} is not empty; give a new folder to --out")
    sources = {name: source_dir / f"{name}.py" for name in names}
    missing = [str(path) for path in sources.values() if not path.is_file()]
    if missing:
        raise UserError(f"no such notebook source: {', '.join(missing)}")
    editions, removed = {}, {}
    for name, path in sources.items():
        notebook = jupytext.read(path)
        removed[name] = student_notebook(notebook, name)
        editions[name] = notebook
    notebook_dir = out / "notebooks"
    notebook_dir.mkdir(parents=True)
    for name, notebook in editions.items():
        jupytext.write(notebook, notebook_dir / f"{name}.ipynb")
        jupytext.write(notebook, notebook_dir / f"{name}.py", fmt="py:percent")
    for extra in ("README.md", "ruff.toml"):
        if (source_dir / extra).is_file():
            shutil.copy2(source_dir / extra, notebook_dir / extra)
    write_book(out)
    check(out, removed, source_dir)
    return removed


def check(out: Path, removed: dict, source_dir: Path = NOTEBOOK_DIR) -> None:
    """Raise if a removed solution's own words, a Solution block, a solution-tagged cell or an
    output is in the student edition in ``out``."""
    for name, gone in removed.items():
        instructor = jupytext.writes(jupytext.read(source_dir / f"{name}.py"), fmt="md")
        for path in (out / "notebooks" / f"{name}.ipynb", out / "notebooks" / f"{name}.py"):
            text = path.read_text()
            found = leaked(gone, instructor, text)
            if found or "<summary>Solution</summary>" in text:
                raise UserError(f"{path}: solution text in the student edition: {found[:1]}")
        notebook = nbformat.read(out / "notebooks" / f"{name}.ipynb", as_version=4)
        for cell in notebook.cells:
            if SOLUTION_TAG in cell.metadata.get("tags", []) or cell.get("outputs"):
                raise UserError(f"{path}: a solution cell or an output was left in it")
