"""The README is the entry point and results/README.md the results log: the README's equation
map is generated from book/equations.md, the tables results/README.md copies or condenses are
those of the files that generate them, and every relative link of both resolves."""

from __future__ import annotations

import csv
import inspect
import re

from tests.course.test_book import resolve
from tests.helpers.course_build import ROOT

README = ROOT / "README.md"
RESULTS_README = ROOT / "results" / "README.md"
NAME = r"`((?:toytree|mujoco_exp)\.[\w.]+)`"


def equation_rows(equations: str) -> list[tuple[int, str, str, list[str]]]:
    """(number, what, the rest of its line, the functions it names) per equation of the page."""
    rows = []
    for m in re.finditer(r"^\*\*\((\d+)\)\*\* (.*)$", equations, flags=re.MULTILINE):
        what, _, rest = m.group(2).partition(": ")
        what = re.sub(r",? with \$.*?\$", "", what)  # the README's table holds no formulas
        rows.append((int(m.group(1)), what, rest, re.findall(NAME, rest)))
    return rows


def equation_table(equations: str) -> list[str]:
    """The README's equation map: one row per equation of book/equations.md."""
    lines = ["| Eq. | what | code |", "| --- | --- | --- |"]
    for number, what, rest, names in equation_rows(equations):
        code = ", ".join(f"`{n}`" for n in dict.fromkeys(names)) or rest.rstrip(".")
        lines.append(f"| ({number}) | {what} | {code} |")
    return lines


def cited_equations(doc: str) -> set[int]:
    """The equation numbers a docstring cites: "(6)", "Eq. 6", "Eq. 6/10", "Eqs. 4-7"."""
    cited = {int(n) for n in re.findall(r"\((\d+)\)", doc)}
    for group in re.findall(r"Eqs?\.\s*(\d+(?:\s*(?:/|,|-|and)\s*\d+)*)", doc):
        for part in re.split(r"\s*(?:/|,|and)\s*", group):
            ends = [int(n) for n in part.split("-")]
            cited.update(range(ends[0], ends[-1] + 1))
    return cited


def table_after(lines: list[str], start: int) -> list[str]:
    """The first Markdown table at or after line ``start``."""
    first = next(k for k in range(start, len(lines)) if lines[k].startswith("|"))
    last = next((k for k in range(first, len(lines)) if not lines[k].startswith("|")), len(lines))
    return lines[first:last]


def cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip("|").split("|")]


def test_the_readme_is_an_entry_point_of_about_150_lines():
    text = README.read_text()
    assert len(text.splitlines()) <= 150
    for heading in (
        "## Quick start",
        "## The folders",
        "## From the paper's equations to the code",
    ):
        assert f"\n{heading}\n" in text, heading
    # the two quick-start commands, word for word
    install = "python3 -m venv .venv && . .venv/bin/activate && pip install -r environment.txt -e ."
    assert f"    {install} && python -m toytree figures\n" in text
    assert f"    {install} && pytest\n" in text


def test_the_readme_equation_map_is_generated_from_book_equations_md():
    """Regenerate on a mismatch: the expected table is in the assertion message."""
    expected = equation_table((ROOT / "book" / "equations.md").read_text())
    lines = README.read_text().splitlines()
    shown = table_after(lines, lines.index(expected[0]))
    assert shown == expected, "\n" + "\n".join(expected)
    assert [int(cells(row)[0].strip("()")) for row in shown[2:]] == list(range(1, 23))


def test_each_equation_s_first_function_cites_it_in_its_docstring():
    rows = equation_rows((ROOT / "book" / "equations.md").read_text())
    checked = 0
    for number, _, _, names in rows:
        if names:
            doc = inspect.getdoc(resolve(names[0])) or ""
            assert number in cited_equations(doc), (number, names[0])
            checked += 1
    assert checked >= 18  # all but (8), (17), (18) and (20), which name no function
    assert cited_equations("Eq. 6/10 and (1); Eqs. 4-5") == {1, 4, 5, 6, 10}


def test_tables_copied_from_a_report_are_the_report_s_lines():
    """A table results/README.md introduces as "the table of `PATH`" is a run of PATH's lines,
    so a regenerated report that changes it fails here until the README is updated."""
    text = RESULTS_README.read_text()
    lines = text.splitlines()
    copies = re.findall(r"the table of\s+`([^`]+)`", text)
    assert copies, "results/README.md copies no report table"
    for source in copies:
        line = next(k for k, row in enumerate(lines) if f"`{source}`" in row)
        table = table_after(lines, line)
        report = (ROOT / source).read_text().splitlines()
        start = report.index(table[0])
        while report[start : start + len(table)] != table:  # the same header may come again
            start = report.index(table[0], start + 1)


def test_the_toy_claims_table_gives_claims_txt_s_verdicts():
    lines = RESULTS_README.read_text().splitlines()
    table = table_after(
        lines, next(k for k, row in enumerate(lines) if row.startswith("| claim |"))
    )
    verdicts = [cells(row)[-1] for row in table[2:]]
    claims = (ROOT / "results" / "toytree" / "claims.txt").read_text()
    assert verdicts == re.findall(r"^    -> (PASS|FAIL)$", claims, flags=re.MULTILINE)
    assert len(verdicts) == 4


def test_the_toy_eqb_study_row_is_eqb_study_csv_s_mean_area():
    """The row of areas under the curve at b = 15, eta_pi = 1e-4, one column per variant."""
    lines = RESULTS_README.read_text().splitlines()
    start = next(k for k, row in enumerate(lines) if row.startswith("| ERB | + EQB (paper) |"))
    [header, _, row] = table_after(lines, start)
    variants = ["erb", "paper", "hard-max", "minus-log2", "sac-plus-bonus", "entropy-kept"]
    variants += ["policy-entropy-kept", "maxentirl"]
    assert len(cells(header)) == len(variants)
    with open(ROOT / "results" / "toytree" / "eqb_study.csv") as f:
        rows = [
            r for r in csv.DictReader(f) if r["branching"] == "15" and r["policy_lr"] == "0.0001"
        ]
    means = []
    for variant in variants:
        auc = [float(r["auc"]) for r in rows if r["variant"] == variant]
        assert len(auc) == 5, variant
        means.append(f"{sum(auc) / len(auc):.3f}")
    assert cells(row) == means


def test_every_relative_link_of_the_two_readmes_resolves():
    for readme in (README, RESULTS_README):
        links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", readme.read_text())
        local = [link for link in links if "://" not in link]
        assert len(local) >= 5, readme
        missing = [link for link in local if not (readme.parent / link).exists()]
        assert missing == [], (readme, missing)
