"""The handout (``python -m coursekit handout``): two A4 pages per lecture notebook, printed
by Chromium offline, with the notebook's equations, figure and questions; and the book's PDF,
with every chapter, its math typeset and every figure of the HTML book."""

from __future__ import annotations

import os
import re
import unicodedata

import jupytext
import pytest
from playwright.sync_api import sync_playwright
from pypdf import PdfReader

from coursekit import BOOK_DIR, NOTEBOOK_DIR, NOTEBOOKS, cli, handout
from tests.helpers.course_build import built_book_html, chapter_pages, launch_chromium


def test_the_lecture_plan_s_questions_are_the_handout_s():
    assert handout.lecture_questions(3) == [
        "With a slow or a fast policy, where does EQB help more?"
    ]
    assert handout.lecture_questions(2) == [
        "What is ERB at fraction 0?",
        "Why is fraction 1 not worse here?",
    ]
    assert handout.lecture_questions(7) == []  # notebook 7 is read after class


def test_a_handout_holds_the_equations_the_figure_and_the_questions_without_hints():
    notebook = jupytext.read(NOTEBOOK_DIR / "02_erb.py")
    page = handout.handout_html("02_erb", notebook)
    assert r"B = B_E \cup B_L" in page  # the batch equation of the opening cell
    assert "What is ERB at fraction 0?" in page
    assert "<summary>" not in page and "Hint" not in page
    prompts = handout.try_this_prompts(notebook)
    assert len(prompts) == 3 and all(p in page for p in map(handout.format_inline, prompts))
    assert "No figure." in page  # not executed: no output to show


def test_the_handout_of_notebook_2_is_two_pages_at_smoke_size(tmp_path, monkeypatch):
    with sync_playwright() as playwright:
        launch_chromium(playwright).close()  # skips without Debian's Chromium
    monkeypatch.setitem(os.environ, "COURSE_SMOKE", "1")
    [(pdf, pages, _)] = list(handout.build(tmp_path, ("02_erb",), None))
    assert pdf == tmp_path / "02_erb.pdf"
    assert pages == 2
    assert pdf.read_bytes().startswith(b"%PDF")


def test_a_page_count_counts_pages(tmp_path):
    one_page = tmp_path / "one.pdf"
    with sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        page = browser.new_page()
        page.set_content(
            "<p style='break-after: page'>1</p><p style='break-after: page'>2</p><p>3</p>"
        )
        page.pdf(path=str(one_page), format="A4")
        browser.close()
    assert handout.page_count(one_page) == 3


def test_a_book_source_that_is_not_a_book_is_one_line_and_exit_2(tmp_path, capsys):
    out = tmp_path / "handouts"
    assert cli.main(["handout", "--out", str(out), "--book-source", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"{tmp_path} is not a book" in error
    assert not out.exists()


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_every_notebook_opens_with_its_objectives_and_prerequisites(name):
    first = jupytext.read(NOTEBOOK_DIR / f"{name}.py").cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# ")
    assert handout.OBJECTIVES in first.source and "**Prerequisites.**" in first.source


TEX = ("$$", "\\begin{", "\\frac", "\\mathbb", "\\gamma", "\\sum")


def words(text: str) -> str:
    """The letters and digits of ``text``, lower case, run together: a PDF's ligatures, its
    outline's lost spaces at line ends and a page's typographic apostrophes read alike."""
    return "".join(re.findall(r"[a-z0-9]+", unicodedata.normalize("NFKC", text).lower()))


def chapter_title(page: str) -> str:
    """The title of a page of the toc: the first line of its Markdown or its notebook."""
    if page.startswith("notebooks/"):
        notebook = jupytext.read(NOTEBOOK_DIR / f"{page.removeprefix('notebooks/')}.py")
        return notebook.cells[0].source.splitlines()[0].removeprefix("# ")
    return (BOOK_DIR / f"{page}.md").read_text().splitlines()[0].removeprefix("# ")


def test_the_book_pdf_holds_every_chapter_in_order_its_math_and_its_figures(tmp_path, monkeypatch):
    """The whole book at the smoke size; its figures are counted against the HTML book's, the
    build that tests/course/test_book.py makes once a session. The book's one-page build is
    most of the time: 350 s of the command's with two MuJoCo runs on both cores."""
    with sync_playwright() as playwright:
        launch_chromium(playwright).close()  # skips without Debian's Chromium
    monkeypatch.setitem(os.environ, "COURSE_SMOKE", "1")
    [(pdf, pages, _)] = list(handout.build(tmp_path, (), BOOK_DIR))
    reader = PdfReader(pdf)
    assert pdf == tmp_path / "book.pdf" and pages == len(reader.pages)
    assert pages >= 100  # 126 at the smoke size: the chapters' text alone is most of them
    texts = [words(page.extract_text()) for page in reader.pages]
    # every chapter heads an entry of the outline, in the toc's order, on a page that shows it
    outline = [
        (words(item.title), reader.get_destination_page_number(item))
        for item in flat(reader.outline)
    ]
    starts = []
    for title in map(words, map(chapter_title, chapter_pages())):
        page = next(number for heading, number in outline if title in heading)
        assert title in texts[page], title
        starts.append(page)
    assert starts == sorted(starts) and len(set(starts)) == len(starts)
    # the math is typeset: none of the TeX that the prose has dozens of is left as text (the
    # code cells' plot labels hold $\\eta_\\pi$, so "$" alone would not do)
    text = "".join(page.extract_text() for page in reader.pages)
    assert [tex for tex in TEX if tex in text] == []
    # every figure of the HTML book, the slider panels' pictures among them, is printed
    html = built_book_html()
    figures = sum((html / f"{page}.html").read_text().count("<img ") for page in chapter_pages())
    assert figures > 20 and sum(len(page.images) for page in reader.pages) == figures


def flat(outline: list) -> list:
    """The entries of a PDF outline, nested lists (an entry's children) flattened."""
    return [
        entry for item in outline for entry in (flat(item) if isinstance(item, list) else [item])
    ]
