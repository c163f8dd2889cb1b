"""The student edition (``python -m coursekit student-edition``): no solution reaches it, every
hint does, no output is left, an unmarked solution stops the build, and the book built from it
(``--book``) shows every hint and no solution."""

from __future__ import annotations

import functools
import html
import os
import re
import shutil
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import jupytext
import nbformat
import pytest

from coursekit import NOTEBOOK_DIR, NOTEBOOKS, cli, student
from toytree.errors import UserError

# A solution's own words, from notebook 1's first "Try this" item.
KNOWN_SOLUTION = "251-265 with b = 5"
# Runs of this many words are a text's own: a solution's are not in its notebook's public text.
RUN = 8


@functools.cache
def edition() -> tuple[Path, dict]:
    out = Path(tempfile.mkdtemp(prefix="student-edition-")) / "edition"
    return out, student.build(out)


def test_no_solution_reaches_the_student_edition_and_every_hint_does():
    out, removed = edition()
    instructor = {n: (NOTEBOOK_DIR / f"{n}.py").read_text() for n in NOTEBOOKS}
    assert KNOWN_SOLUTION in " ".join(instructor["01_irl_on_a_tree"].replace("#", "").split())
    for name in NOTEBOOKS:
        solutions = instructor[name].count(student.SOLUTION_OPEN)
        hints = instructor[name].count(student.HINT_OPEN)
        assert solutions >= 3 and len(removed[name].solutions) == solutions, name
        assert removed[name].hints == hints == solutions, name
        for path in (out / "notebooks" / f"{name}.ipynb", out / "notebooks" / f"{name}.py"):
            text = path.read_text()
            assert "<summary>Solution</summary>" not in text
            assert text.count(student.HINT_OPEN) == hints, path
            assert KNOWN_SOLUTION not in " ".join(text.replace("#", "").split())
        notebook = nbformat.read(out / "notebooks" / f"{name}.ipynb", as_version=4)
        assert all(not c.get("outputs") for c in notebook.cells if c.cell_type == "code")
        code = [c.source for c in notebook.cells if c.cell_type == "code"]
        original = nbformat.read(NOTEBOOK_DIR / f"{name}.ipynb", as_version=4)
        assert code == [c.source for c in original.cells if c.cell_type == "code"], name


def test_the_student_book_keeps_the_questions_and_not_what_to_look_for():
    out, _ = edition()
    lecture = (out / "book" / "lecture.md").read_text()
    assert "| minutes | segment | show | ask |" in lecture
    assert "which level of the path lights up first, and why?" in lecture
    assert "Look for" not in lecture
    assert (out / "book" / "notebooks").resolve() == (out / "notebooks").resolve()
    assert (out / "book" / "_toc.yml").read_text() == (student.BOOK_DIR / "_toc.yml").read_text()


def test_the_check_catches_a_solution_line_copied_into_a_student_notebook():
    out, removed = edition()
    copy = out.parent / "tampered"
    shutil.copytree(out, copy, symlinks=True)
    path = copy / "notebooks" / "01_irl_on_a_tree.py"
    solutions = removed["01_irl_on_a_tree"].solutions
    leaked = next(line for text in solutions for line in text.splitlines() if "153-157" in line)
    path.write_text(path.read_text() + "\n# %% [markdown]\n# " + leaked.strip() + "\n")
    with pytest.raises(UserError, match="solution text in the student edition"):
        student.check(copy, removed)


def notebooks_with(tmp_path: Path, old: str, new: str) -> Path:
    """A copy of the notebooks' sources with one edit in notebook 1."""
    source = tmp_path / "source"
    source.mkdir()
    shutil.copy2(NOTEBOOK_DIR / "01_irl_on_a_tree.py", source)
    path = source / "01_irl_on_a_tree.py"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return source


@pytest.mark.parametrize(
    ("new", "message"),
    [
        ("<details><summary>Answer</summary>", "titled 'Answer' is neither a Hint nor"),
        ("**Solution.**", "says 'solution' outside a marked Solution block"),
    ],
)
def test_an_unmarked_solution_stops_the_build(tmp_path, new, message):
    source = notebooks_with(tmp_path, student.SOLUTION_OPEN, new)
    with pytest.raises(UserError, match=message):
        student.build(tmp_path / "out", ("01_irl_on_a_tree",), source)
    assert not (tmp_path / "out").exists()


def test_a_cell_tagged_solution_is_left_out(tmp_path):
    source = notebooks_with(
        tmp_path,
        "# %%\nfrom toytree import course, plots",
        '# %% tags=["solution"]\nanswer = 42\n\n# %%\nfrom toytree import course, plots',
    )
    removed = student.build(tmp_path / "out", ("01_irl_on_a_tree",), source)
    assert "answer = 42" in removed["01_irl_on_a_tree"].solutions
    assert "answer = 42" not in (tmp_path / "out" / "notebooks" / "01_irl_on_a_tree.py").read_text()


def test_a_folder_that_is_not_empty_is_one_line_and_exit_2(tmp_path, capsys):
    (tmp_path / "kept.txt").write_text("mine")
    assert cli.main(["student-edition", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "is not empty" in error
    assert (tmp_path / "kept.txt").read_text() == "mine"


def word_runs(text: str) -> set[tuple[str, ...]]:
    """Every run of ``RUN`` words of ``text``, Markdown or HTML (tags and punctuation, and so
    the markup of either, are left out)."""
    words = re.findall(r"[a-z0-9]+", html.unescape(re.sub(r"<[^>]+>", " ", text)).lower())
    return {tuple(words[i : i + RUN]) for i in range(len(words) - RUN + 1)}


class Prose(HTMLParser):
    """The text of a built page outside its cells' outputs: what the edition says, not what a
    notebook computes when it runs (a solution may quote a result that its notebook prints)."""

    def __init__(self, page: str) -> None:
        super().__init__()
        self.depth, self.parts = 0, []
        self.feed(page)

    def handle_starttag(self, tag: str, attrs: list) -> None:
        if tag == "div" and (self.depth or "cell_output" in (dict(attrs).get("class") or "")):
            self.depth += 1

    def handle_endtag(self, tag: str) -> None:
        if tag == "div" and self.depth:
            self.depth -= 1

    def handle_data(self, data: str) -> None:
        if not self.depth:
            self.parts.append(data)


def test_the_book_built_from_the_student_edition_shows_every_hint_and_no_solution(
    tmp_path, monkeypatch
):
    """The documented command at the smoke size: 390 s with two MuJoCo runs on both cores of
    the machine, 90 s of CPU time."""
    monkeypatch.setitem(os.environ, "COURSE_SMOKE", "1")
    out = tmp_path / "edition"
    assert cli.main(["student-edition", "--out", str(out), "--book"]) == 0
    built = out / "book" / "_build" / "html"
    _, removed = edition()
    for name in NOTEBOOKS:
        page = (built / "notebooks" / f"{name}.html").read_text()
        assert "<summary>Solution</summary>" not in page, name
        hints = re.findall(r"<summary>Hint</summary>(.*?)</details>", page, re.S)
        assert len(hints) == removed[name].hints, name
        public = jupytext.writes(jupytext.read(NOTEBOOK_DIR / f"{name}.py"), fmt="md")
        for solution in removed[name].solutions:
            public = public.replace(solution, "")
        # what only the solutions say (hundreds of runs of words in each notebook) is not shown
        own = set().union(*map(word_runs, removed[name].solutions)) - word_runs(public)
        prose = " ".join(Prose(page).parts)
        assert len(own) > 100 and not own & word_runs(prose), name
        # while the hints' words are, run for run: the comparison does see the rendered text
        kept = word_runs(
            " ".join(re.findall(r"<summary>Hint</summary>(.*?)</details>", public, re.S))
        )
        assert kept and kept <= word_runs(" ".join(hints)), name
    assert "Look for" not in (built / "lecture.html").read_text()
