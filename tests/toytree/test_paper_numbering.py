"""The paper's numbering (``toytree.paper``): every "Table N", "Figure N" and "Eq. N" in the
README files, the notebooks, the book and the packages' sources names an entry of the mapping,
and a table or figure is named with its subject nearby; the mapping itself matches the paper's
LaTeX source where that source is at hand."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from toytree import paper

ROOT = Path(__file__).resolve().parents[2]
SKIP = {".venv", "_build", "_vendor", "node_modules", ".git", ".pytest_cache", "runs"}
MENTION = re.compile(
    r"\b(?P<kind>Tables?|Figures?|Figs?\.|Eqs?\.|Equations?)\s*"
    r"(?P<numbers>\d+(?:\s*(?:-|–|,|and|to)\s*\d+)*)"
)
KINDS = {"tab": "table", "fig": "figure", "eq.": "eq", "eqs": "eq", "equ": "eq"}
WINDOW = 300  # characters each side of a mention, within its paragraph, searched for a cue


def scanned_files() -> list[Path]:
    """The README files and other Markdown, the notebooks' sources, and the packages."""
    files = [p for p in ROOT.rglob("*.md") if not SKIP & set(p.relative_to(ROOT).parts)]
    files += sorted((ROOT / "notebooks").glob("*.py"))
    for package in ("toytree", "mujoco_exp"):
        files += sorted((ROOT / package).rglob("*.py"))
    return sorted(files)


def numbers_of(text: str) -> list[int]:
    """ "4-7" -> 4, 5, 6, 7; "10 and 21, 22" -> 10, 21, 22."""
    numbers = []
    for part in re.split(r"\s*(?:,|and)\s*", text):
        ends = [int(n) for n in re.split(r"\s*(?:-|–|to)\s*", part) if n]
        numbers += list(range(ends[0], ends[-1] + 1)) if ends[-1] >= ends[0] else [0]
    return numbers


def mentions(text: str):
    """(kind, number, window) for every paper number in ``text``; the window is the text
    around the mention, cut at blank lines."""
    for m in MENTION.finditer(text):
        start = max(text.rfind("\n\n", 0, m.start()), m.start() - WINDOW, 0)
        end = text.find("\n\n", m.end())
        end = min(end if end >= 0 else len(text), m.end() + WINDOW)
        kind = KINDS[m.group("kind")[:3].lower()]
        window = re.sub(r"\s*\n\s*(?:#+ )?\s*", " ", text[start:end])  # its lines joined
        for number in numbers_of(m.group("numbers")):
            yield kind, number, window


def cue_in(cue: str, window: str) -> bool:
    """Words ignoring case; acronyms and numbers ("JS", "70") exactly."""
    if cue == cue.upper():
        return cue in window
    return cue.lower() in window.lower()


def problems(text: str) -> list[str]:
    """One line per mention of a number the mapping lacks, or of a table or figure whose
    window holds none of its cues (a number that names another table or figure)."""
    found = []
    for kind, number, window in mentions(text):
        if kind == "eq":
            if number not in paper.EQUATIONS:
                found.append(f"Eq. {number}: the paper has Eq. 1-{max(paper.EQUATIONS)}")
            continue
        entries = paper.TABLES if kind == "table" else paper.FIGURES
        if number not in entries:
            found.append(f"{kind} {number}: not in toytree.paper")
            continue
        subject, cues = entries[number]
        if not any(cue_in(cue, window) for cue in cues):
            found.append(f"{kind} {number} ({subject}) without any of {cues} near it")
    return found


def test_every_paper_number_in_the_repository_is_in_the_mapping_and_right():
    bad = [
        f"{path.relative_to(ROOT)}: {line}"
        for path in scanned_files()
        for line in problems(path.read_text(encoding="utf-8"))
    ]
    assert not bad, "\n".join(bad)


def test_the_check_fails_on_a_wrong_or_missing_number():
    """The wrong mentions this test was written against, and numbers the paper lacks."""
    assert problems("The headline table (paper Tables 2-4), iterations to 50, 70 and 90%")
    assert problems("The paper's Table 2 counts the iterations until 50%, 70% and 90%.")
    assert problems("The paper's Figure 3 runs the tree at three eta_pi.")
    assert problems("the tree grid (Figure 3) and shaky hands (Figure 2, right)")
    assert problems("V_EQB (Eq. 23)") and problems("Table 5, 70%") and problems("Figure 17")
    assert not problems("the paper's Tables 3, 1 and 4 (iterations to 50, 70 and 90%)")
    assert not problems("the tree grid (Figure 2) and shaky hands (Figure 1, right)")
    assert not problems("EQB's target (Eq. 4-7) and the appendix's (Eq. 19 and 22)")
    assert numbers_of("4-7") == [4, 5, 6, 7] and numbers_of("10 and 21, 22") == [10, 21, 22]


def test_level_tables_are_the_papers():
    assert [paper.level_table(level) for level in (0.5, 0.7, 0.9)] == [3, 1, 4]
    assert paper.level_tables_text() == "Tables 3, 1 and 4"
    for level, number in paper.LEVEL_TABLES.items():
        assert f"{level:.0%}" in paper.TABLES[number][0]


PAPER_SOURCE = Path(os.environ.get("PAPER_SOURCE", ROOT.parent / "shared" / "paper"))


def paper_source() -> str:
    files = sorted(PAPER_SOURCE.glob("*.t*")) if PAPER_SOURCE.is_dir() else []
    if not files:
        pytest.skip(f"the paper's LaTeX source is not at {PAPER_SOURCE} (set PAPER_SOURCE)")
    return "\n".join(f.read_text(encoding="utf-8", errors="replace") for f in files)


def test_the_mapping_matches_the_papers_source():
    """Floats numbered in the order of the source, equations by their numbered lines."""
    source = paper_source()
    tables = re.findall(r"\\begin\{table\}.*?\\caption\{(.*?)\}", source, re.S)
    assert len(tables) == len(paper.TABLES)
    for (subject, _), caption in zip(paper.TABLES.values(), tables, strict=True):
        share = re.search(r"(\d+)\\%", caption)
        if share:
            assert f"{share.group(1)}%" in subject, (subject, caption)
        else:
            assert "Expert Performance" in caption and "expert performance" in subject
    figures = re.findall(r"\\begin\{figure\*?\}.*?\\end\{figure\*?\}", source, re.S)
    assert len(figures) == len(paper.FIGURES)
    captions = [re.search(r"\\caption\{(.*)\}", f, re.S).group(1) for f in figures]
    assert "tree MDP" in captions[0] and "shaky hands" in captions[0]
    assert "branching factor 10" in captions[1] and "eta" in captions[1]
    assert "MaxEntIRL" in captions[2] and "Deterministic" in captions[2]
    assert "Jensen-Shannon" in captions[3] and "Deterministic" in captions[3]
    for number, caption in enumerate(captions, 1):
        cues = paper.FIGURES[number][1]
        assert any(cue_in(cue, caption) for cue in cues), (number, caption)
    numbered = 0
    source = re.sub(r"\\begin\{cases\}.*?\\end\{cases\}", "", source, flags=re.S)
    for body in re.findall(r"\\begin\{(align|equation)\}(.*?)\\end\{\1\}", source, re.S):
        numbered += sum("\\nonumber" not in line for line in body[1].split("\\\\"))
    assert numbered == len(paper.EQUATIONS) == max(paper.EQUATIONS)


def test_the_books_equation_map_has_every_equation_of_the_mapping():
    text = (ROOT / "book" / "equations.md").read_text(encoding="utf-8")
    numbers = [int(n) for n in re.findall(r"^\*\*\((\d+)\)\*\*", text, re.M)]
    assert numbers == sorted(paper.EQUATIONS)
