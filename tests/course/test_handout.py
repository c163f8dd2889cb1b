"""The handout (``python -m coursekit handout``): two A4 pages per lecture notebook, printed
by Chromium offline, with the notebook's equations, figure and questions."""

from __future__ import annotations

import os

import jupytext
import pytest
from playwright.sync_api import sync_playwright

from coursekit import NOTEBOOK_DIR, NOTEBOOKS, handout
from tests.helpers.course_build import launch_chromium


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
    [(pdf, pages, _)] = list(handout.build(tmp_path, ("02_erb",), book=False))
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


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_every_notebook_opens_with_its_objectives_and_prerequisites(name):
    first = jupytext.read(NOTEBOOK_DIR / f"{name}.py").cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# ")
    assert handout.OBJECTIVES in first.source and "**Prerequisites.**" in first.source
