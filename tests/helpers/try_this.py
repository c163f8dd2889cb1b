"""Reading the "Try this" section of a notebook: its numbered items, and each item's Solution
block, for the tests that check what the solutions quote."""

from __future__ import annotations

import functools
import re

import jupytext

from coursekit.student import SOLUTION_OPEN
from tests.helpers.course_build import ROOT


@functools.cache
def try_this_items(name: str) -> dict[int, str]:
    """The numbered items of the notebook's "## Try this" section, by number."""
    notebook = jupytext.read(ROOT / "notebooks" / f"{name}.py")
    sections = [
        c.source.split("## Try this\n", 1)[1]
        for c in notebook.cells
        if c.cell_type == "markdown" and re.search(r"^## Try this$", c.source, flags=re.MULTILINE)
    ]
    assert len(sections) == 1, name
    section = re.split(r"^#", sections[0], flags=re.MULTILINE)[0]  # up to the next heading
    parts = re.split(r"^(\d+)\. ", section, flags=re.MULTILINE)
    return {int(number): text for number, text in zip(parts[1::2], parts[2::2], strict=True)}


def solution(name: str, item: int) -> str:
    """The text of one item's Solution block, with its lines joined (prose wraps anywhere)."""
    text = try_this_items(name)[item]
    start = text.index(SOLUTION_OPEN) + len(SOLUTION_OPEN)
    return " ".join(text[start : text.index("</details>", start)].split())


def assert_quoted(name: str, item: int, *quoted: str) -> None:
    text = solution(name, item)
    missing = [q for q in quoted if q not in text]
    assert missing == [], (name, item, missing)
