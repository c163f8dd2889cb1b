"""The course book builds offline with every warning an error, and links nothing outside itself."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

from tests.helpers.course_build import ROOT, built_book_html, chapter_pages


def test_book_builds_every_chapter_of_the_toc():
    html = built_book_html()
    for page in chapter_pages():
        assert (html / f"{page}.html").stat().st_size > 0, page


def test_book_loads_nothing_from_the_network():
    html = built_book_html()
    for page in chapter_pages():
        text = (html / f"{page}.html").read_text()
        # scripts, styles, images and frames must be local (a link in the prose may be absolute)
        remote = re.findall(
            r'<(?:script|link|img|iframe)\b[^>]*(?:src|href)="(https?:[^"]+)"', text
        )
        assert remote == [], (page, remote)
        assert "_static/mathjax/tex-svg.js" in text, page
    assert (html / "_static" / "mathjax" / "tex-svg.js").stat().st_size > 1_000_000


def resolve(dotted: str) -> object:
    """The object a dotted name refers to: the longest importable module, then attributes."""
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:split]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[split:]:
            obj = getattr(obj, attribute)
        return obj
    raise ModuleNotFoundError(dotted)


def test_equation_map_names_only_functions_that_exist():
    text = (ROOT / "book" / "equations.md").read_text()
    names = re.findall(r"`((?:toytree|mujoco_exp)\.[\w.]+)`", text)
    assert len(names) >= 15
    for name in names:
        assert callable(resolve(name)), name
    numbers = [int(n) for n in re.findall(r"^\*\*\((\d+)\)\*\*", text, flags=re.MULTILINE)]
    assert numbers == list(range(1, 23))  # every equation of the paper, in order


def test_no_control_characters_in_any_source():
    """A control character (a backslash escape gone wrong, say \\a in "\\approx") renders as
    a MathJax error or nothing at all; no source of the course or the code may hold one."""
    root = Path(__file__).resolve().parents[2]
    bad = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
    sources = [
        p
        for pattern in (
            "notebooks/*.py",
            "notebooks/*.ipynb",
            "book/*.md",
            "*.md",
            "toytree/*.py",
            "mujoco_exp/*.py",
            "results/**/README.md",
        )
        for p in root.glob(pattern)
    ]
    assert len(sources) > 20
    offenders = [
        f"{p.relative_to(root)}:{n}"
        for p in sources
        for n, line in enumerate(p.read_text().splitlines(), 1)
        if bad.search(line)
    ]
    assert offenders == []


def test_book_leaves_out_the_self_checks_and_says_its_sliders_are_static():
    html = built_book_html()
    chapters = {p.stem: p.read_text() for p in (html / "notebooks").glob("0*.html")}
    assert sorted(chapters) == sorted(
        page.removeprefix("notebooks/") for page in chapter_pages() if page.startswith("notebooks/")
    )
    for name, text in chapters.items():
        assert "slowest redraw" not in text and "redraws, slowest" not in text, name
    for name in ("02_erb", "03_eqb", "04_shaky_hands", "05_branching"):
        assert "A static picture of the slider" in chapters[name], name
