"""toytree.reproduction: the toy's committed results read back, documented costs quoted."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from toytree import reproduction

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"


def test_the_committed_claims_parse_to_the_verdicts_of_the_curves():
    from toytree.claims import ClaimChecker, claims_report
    from toytree.experiments import read_curves

    curves = read_curves(str(RESULTS / "toytree" / "curves.csv"))
    parsed = reproduction.parse_claims((RESULTS / "toytree" / "claims.txt").read_text())
    checked = ClaimChecker(curves).all()
    assert [(c.key, c.passed) for c in parsed.claims] == [(c.key, c.passed) for c in checked]
    assert [c.statement for c in parsed.claims] == [c.statement for c in checked]
    assert [c.rule for c in parsed.claims] == [c.rule for c in checked]
    assert [c.measured for c in parsed.claims] == [
        tuple(line.strip() for line in c.lines) for c in checked
    ]
    assert (parsed.passed, parsed.total) == (sum(c.passed for c in checked), len(checked))
    assert parsed.source == "results/toytree/curves.csv"
    # the report the command writes parses back to itself
    again = reproduction.parse_claims(claims_report(curves, "somewhere"))
    assert again.claims == parsed.claims and again.source == "somewhere"


def test_a_claims_report_that_is_not_one_or_contradicts_itself_is_refused():
    with pytest.raises(ValueError, match="not a toytree claims report"):
        reproduction.parse_claims("hello\nworld\n3 of 4 claims PASS")
    text = (RESULTS / "toytree" / "claims.txt").read_text()
    with pytest.raises(ValueError, match="summary line"):
        reproduction.parse_claims(text.rsplit("\n", 2)[0])
    lines = text.strip().splitlines()
    passed, _, total = lines[-1].split()[:3]
    wrong = "\n".join(lines[:-1] + [f"{int(passed) - 1} of {total} claims PASS"])
    with pytest.raises(ValueError, match="the verdicts say"):
        reproduction.parse_claims(wrong)


def test_the_diagnosis_returns_parse_from_its_output():
    settings, returns = reproduction.parse_diagnosis(
        "terminal leaf, seed 0\n\nerb: true return 3.18 at iteration 300, 4.02 at 1000\n"
        "  iteration 300: pi(up | off-path child) 0.19\nbc: true return -0.5 at iteration 3, 1 at 7"
    )
    assert settings == "terminal leaf, seed 0"
    assert returns == {"erb": {300: 3.18, 1000: 4.02}, "bc": {3: -0.5, 7: 1.0}}
    committed = (RESULTS / "toytree" / "shaky_hands_diagnosis.txt").read_text()
    assert sorted(reproduction.parse_diagnosis(committed)[1]) == [
        "bc",
        "erb",
        "erb+eqb",
        "maxentirl",
    ]
    with pytest.raises(ValueError):
        reproduction.parse_diagnosis("settings only\n")


def test_the_diagnosis_optima_parse_from_its_output():
    optimum = (
        "  soft optimum at alpha {}, last path node: Q(left, into the leaf) {}, Q(up) {}, "
        "pi(left) 0.15"
    )
    text = "\n".join(
        [
            "terminal leaf, seed 0",
            "",
            "erb: true return 3.18 at iteration 300, 4.02 at 1000",
            optimum.format(1, 9.67, 11.37),
            optimum.format(0.001, 9.67, 9.18),
            "bc: true return 3.66 at iteration 300, 3.71 at 1000",
        ]
    )
    assert reproduction.parse_diagnosis_optima(text) == {
        "erb": {1.0: (9.67, 11.37), 0.001: (9.67, 9.18)}
    }
    committed = (RESULTS / "toytree" / "shaky_hands_diagnosis.txt").read_text()
    assert sorted(reproduction.parse_diagnosis_optima(committed)) == ["erb", "erb+eqb", "maxentirl"]
    with pytest.raises(ValueError, match="no 'soft optimum"):
        reproduction.parse_diagnosis_optima(text.split("\n  soft")[0])
    with pytest.raises(ValueError, match="before any"):
        reproduction.parse_diagnosis_optima("settings\n" + optimum.format(1, 1.0, 2.0))


def test_documented_quotes_the_clause_of_a_cost(tmp_path):
    path = tmp_path / "README.md"
    path.write_text(
        "# Title\n\nFirst sentence. Speed (both cores idle): the full run takes\n"
        "35.7 s wall; one slider position takes 3 s. Last.\n\nOther paragraph takes 9 s.\n"
    )
    quoted = reproduction.documented(path, "the full run takes")
    assert quoted == "Speed (both cores idle): the full run takes 35.7 s wall"
    assert reproduction.documented(path, "slider position") == "one slider position takes 3 s."
    assert reproduction.documented(path, "Other paragraph") == "Other paragraph takes 9 s."
    with pytest.raises(ValueError, match="does not contain"):
        reproduction.documented(path, "not there")
    docstring = tmp_path / "script.py"
    docstring.write_text('"""Does it.\n\nUsage: python script.py (about 30 s on one core).\n"""\n')
    assert reproduction.documented(docstring, "Usage:") == (
        "Usage: python script.py (about 30 s on one core)."
    )


def test_markdown_table_escapes_pipes():
    assert reproduction.markdown_table(["a", "b"], [[1, "x|y"]]) == (
        "| a | b |\n| --- | --- |\n| 1 | x\\|y |"
    )


def test_curves_difference_matches_curves_by_their_columns():
    from toytree.experiments import Curves

    def curves(returns, seeds=(0, 1)) -> Curves:
        n = len(seeds)
        return Curves(
            ["tree"] * n,
            np.full(n, 10),
            np.full(n, 6),
            np.zeros(n),
            np.full(n, 1e-3),
            ["erb"] * n,
            np.array(seeds),
            np.array(returns, dtype=float),
        )

    committed = curves([[0.0, 1.0, 2.0], [0.0, 1.5, 3.0]])
    assert reproduction.curves_difference(committed, committed) == 0.0
    ours = curves([[0.0, 1.5, 3.25]], seeds=(1,))
    assert reproduction.curves_difference(ours, committed) == pytest.approx(0.25)
    assert math.isnan(reproduction.curves_difference(curves([[0.0, 1.0]], (0,)), committed))
    assert math.isnan(reproduction.curves_difference(curves([[0.0, 1.0, 2.0]], (7,)), committed))


def test_tree_grid_holds_the_claims_measures_in_the_figure_order():
    from toytree.claims import auc, t90
    from toytree.experiments import read_curves

    curves = read_curves(str(RESULTS / "toytree" / "curves.csv"))
    grid = reproduction.tree_grid(curves)
    tree = np.array(curves.experiment) == "tree"
    branchings = sorted(set(curves.branching[tree].tolist()))
    lrs = sorted(set(curves.policy_lr[tree].tolist()), reverse=True)
    assert list(grid) == [(b, lr) for b in branchings for lr in lrs]
    expert = float(curves.depth[0])
    for (b, lr), cell in grid.items():
        assert sorted(cell) == ["erb", "erb+eqb", "maxentirl"]
        for method, measures in cell.items():
            runs = curves.select(experiment="tree", branching=b, policy_lr=lr, method=method)
            np.testing.assert_array_equal(measures["t90"], t90(runs, expert))
            np.testing.assert_array_equal(measures["auc"], auc(runs, expert))
    table = reproduction.tree_grid_table(grid, curves.returns.shape[1] - 1, {"erb": "ERB"})
    lines = table.splitlines()
    assert len(lines) == 2 + len(grid)
    assert "T90 ERB" in lines[0] and "AUC maxentirl" in lines[0]
    assert lines[-1].startswith(f"| {branchings[-1]} | {lrs[-1]:g} |")


def test_recompute_note_lists_commands_and_costs():
    note = reproduction.recompute_note(["a --b", "c"], [("README.md", "35 s"), ("measured", "2 s")])
    assert note == (
        "Command line, from the repository's root:\n\n```bash\na --b\nc\n```\n\n"
        "- cost, README.md: 35 s\n- cost, measured: 2 s"
    )
