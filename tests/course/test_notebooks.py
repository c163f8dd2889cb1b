"""Every course notebook runs top to bottom in smoke mode, and its key numbers are the package's.

Each notebook is executed once (nbclient, COURSE_SMOKE=1) with a probe cell appended that
prints the notebook's key values as JSON; the tests compare them with values computed here from
the package directly, so a notebook that shows numbers the package does not produce fails.
"""

from __future__ import annotations

import functools
import json
import os

import jupytext
import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

from tests.helpers.course_build import ROOT
from toytree import TreeMDP, expert_return, learning_curves, recipes, train
from toytree.levels import first_at_or_above

NOTEBOOKS = ROOT / "notebooks"
NAMES = sorted(path.stem for path in NOTEBOOKS.glob("0*.py"))

# What each notebook hands to its test: Python expressions evaluated in its kernel at the end.
PROBES = {
    "01_irl_on_a_tree": {
        "iterations": "config.iterations",
        "returns": "result.returns.tolist()",
        "learned_q": "learned_q.tolist()",
        "exact_q": "exact.q[path, 0].tolist()",
    },
    "02_erb": {
        "same": "bool(same)",
        "fractions": "FRACTIONS",
        "erb_final_half": "float(course_curves.curves(fraction_config(0.5), 'erb', SEEDS)"
        "[:, -1].mean())",
        "config": "dataclasses.asdict(base)",
        "seeds": "SEEDS",
        "redraws": "len(fraction_panel.redraw_seconds)",
        "fraction_value": "fraction_panel.slider.value",
    },
    "03_eqb": {
        "worst": "worst",
        "kept": "[v_kept, v_grid]",
        "etas": "ETAS",
        "advantage": "{str(k): v for k, v in advantage.items()}",
        "config": "dataclasses.asdict(base)",
        "seeds": "SEEDS",
        "caption_after_move": "eta_panel.caption.value",
        "slider_value": "eta_panel.slider.value",
        "study_gains": "[gain, from_action, from_bonus]",
        "behind": "{str(k): v for k, v in behind.items()}",
    },
    "04_shaky_hands": {
        "slip_rate": "slips / steps",
        "steps": "steps",
        "config": "dataclasses.asdict(base)",
        "seeds": "SEEDS",
        "shaky": "SHAKY",
        "plateau": "{m: v.tolist() for m, v in plateau.items()}",
        "holds": "holds",
        "leaf_plateau": "{m: float(v) for m, v in leaf_plateau.items()}",
        "holds_terminal": "holds_terminal",
        "climbs": "{m: v.tolist() for m, v in climbs.items()}",
    },
    "05_branching": {
        "gains": "{str(b): g for b, g in gains.items()}",
        "config": "dataclasses.asdict(base)",
        "seeds": "SEEDS",
        "areas": "{str(b): a for b, a in areas.items()}",
        "halfway": "{str(b): {m: float(h) for m, h in v.items()} for b, v in halfway.items()}",
        "eqb_behind": "eqb_behind",
    },
    "06_mujoco": {
        "shared": "[mujoco_exp.sac.bootstrapped_target is recipes.bootstrapped_target,"
        " mujoco_exp.irl.erb_batch is recipes.erb_batch]",
        "experts": "sorted(experts)",
        "live_rows": "{k: len(v) for k, v in live_rows.items()}",
        "live_iterations": "LIVE_ITERATIONS",
        "stability": "stability",
    },
    "07_paper_reproduced": {
        "grid": "{f'{b},{lr!r},{m}': {k: v.tolist() for k, v in cell[m].items()}"
        " for (b, lr), cell in grid.items() for m in cell}",
        "plateaus": "{m: v.tolist() for m, v in plateaus.items()}",
        "diagnosis": "diagnosis_returns",
        "claims": "[[c.key, c.passed] for c in claims_file.claims]",
        "claims_summary": "[claims_file.passed, claims_file.total]",
        "claims_consistent": "claims_consistent",
        "hopper_ours": "{b: {f'{lv:g}': list(x) for lv, x in v.items()} for b, v in ours.items()}",
        "hopper_paper": "{b: {f'{lv:g}': list(x) for lv, x in v.items()}"
        " for b, v in paper.items()}",
        "stability": "{m: dataclasses.asdict(v) for m, v in stability.items()}",
        "not_run": "not_run_studies",
        "recomputed": "recomputed",
    },
}
MARKER = "COURSE-PROBE "


def probe_cell(name: str) -> nbformat.NotebookNode:
    values = ", ".join(f"{key!r}: {expr}" for key, expr in PROBES[name].items())
    source = (
        f"import dataclasses, json\nprint({MARKER!r} + json.dumps({{{values}}}, default=float))"
    )
    return nbformat.v4.new_code_cell(source)


@functools.cache
def executed(name: str) -> tuple[nbformat.NotebookNode, dict]:
    """The notebook run in smoke mode (from its .py source) and its probe's values."""
    notebook = jupytext.read(NOTEBOOKS / f"{name}.py")
    notebook.cells.append(probe_cell(name))
    before = os.environ.get("COURSE_SMOKE")
    os.environ["COURSE_SMOKE"] = "1"  # the kernel inherits the environment
    try:
        NotebookClient(
            notebook,
            timeout=300,
            kernel_name="python3",
            resources={"metadata": {"path": str(NOTEBOOKS)}},
        ).execute()
    finally:
        if before is None:
            del os.environ["COURSE_SMOKE"]
        else:
            os.environ["COURSE_SMOKE"] = before
    text = "".join(out.get("text", "") for out in notebook.cells[-1].outputs)
    return notebook, json.loads(text.split(MARKER, 1)[1])


def config_of(values: dict):
    from toytree import ToyConfig

    tuples = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
    return ToyConfig(**tuples)


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs_in_smoke_mode_without_errors_or_warnings(name):
    notebook, _ = executed(name)
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            assert output.output_type != "error", (name, output.get("evalue"))
            # The precompute bar is a widget that leaves an empty output when it is done; a
            # bar on stderr shows in JupyterLab as a pink box, which looks like an error.
            assert "precomputing" not in json.dumps(output), (name, output)
            if output.output_type == "stream" and output.name == "stderr":
                assert name == "06_mujoco", (name, output.text[-500:])
                # only the live MuJoCo run's progress bars may write to stderr
                lines = [
                    line for line in output.text.replace("\r", "\n").splitlines() if line.strip()
                ]
                assert all("it/s" in line or "s/it" in line or "%|" in line for line in lines), (
                    name,
                    output.text[-500:],
                )


@pytest.mark.parametrize("name", NAMES)
def test_paired_ipynb_matches_its_py_source_and_has_no_outputs(name):
    source = jupytext.read(NOTEBOOKS / f"{name}.py")
    paired = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    assert paired.metadata.get("jupytext", {}).get("formats") == "ipynb,py:percent"
    assert [(c.cell_type, c.source) for c in paired.cells] == [
        (c.cell_type, c.source) for c in source.cells
    ]
    assert all(
        not c.get("outputs") and c.get("execution_count") is None
        for c in paired.cells
        if c.cell_type == "code"
    )


def test_first_code_cell_reads_the_smoke_switch():
    for name in NAMES:
        first = next(
            c for c in jupytext.read(NOTEBOOKS / f"{name}.py").cells if c.cell_type == "code"
        )
        assert "course.smoke_mode()" in first.source, name


def test_notebook_1_learner_is_the_package_learner_and_matches_soft_value_iteration():
    _, probe = executed("01_irl_on_a_tree")
    from toytree import ToyConfig

    config = ToyConfig(branching=3, depth=4, iterations=probe["iterations"])
    expected = train(config, "maxentirl", seed=0).returns
    np.testing.assert_array_equal(probe["returns"], expected)
    # before learning: the uniform policy's exact return sum_k 3^-k
    assert probe["returns"][0] == pytest.approx(sum(3.0**-k for k in range(1, 5)))
    assert probe["returns"][-1] > probe["returns"][0]
    # the critic along the path is within 0.5 of the exact soft values even after a smoke run
    np.testing.assert_allclose(probe["learned_q"], probe["exact_q"], atol=0.5)


def test_notebook_2_erb_at_fraction_zero_is_maxentirl_and_numbers_are_the_package_s():
    _, probe = executed("02_erb")
    assert probe["same"] is True
    config = config_of(probe["config"]).with_(expert_fraction=0.5)
    curves = learning_curves(config, "erb", range(probe["seeds"]))
    assert probe["erb_final_half"] == pytest.approx(curves[:, -1].mean(), abs=0, rel=1e-12)
    assert 0 < probe["erb_final_half"] <= expert_return(config)
    # the first drawing, then one per change of value: to the last fraction, to the second, and
    # back to where the text left the slider (0.5)
    path = [0.5, probe["fractions"][-1], probe["fractions"][1], 0.5]
    assert probe["redraws"] == 1 + sum(a != b for a, b in zip(path, path[1:], strict=False))
    assert probe["fraction_value"] == 0.5


def test_notebook_3_eqb_closed_form_equals_brute_force_and_slider_redraws():
    _, probe = executed("03_eqb")
    assert probe["worst"] < 1e-5
    assert probe["kept"][0] == pytest.approx(probe["kept"][1], abs=1e-5)
    base = config_of(probe["config"])
    assert probe["etas"] == [1e-4, 1e-3, 1e-2]  # the smoke slider: 10^-4 .. 10^-2 in decades
    for eta in probe["etas"]:
        finals = {
            m: learning_curves(base.with_(policy_lr=eta), m, range(probe["seeds"]))[:, -1]
            for m in ("erb", "erb+eqb")
        }
        expected = finals["erb+eqb"].mean() - finals["erb"].mean()
        assert probe["advantage"][str(eta)] == pytest.approx(expected, rel=1e-12, abs=1e-12)
    # the last move of the notebook put the slider at 1e-4; the caption is that position's table
    assert probe["slider_value"] == pytest.approx(1e-4)
    assert "erb+eqb" in probe["caption_after_move"]
    # "the expert's next action does most of the work at the slow policy; the bonus alone
    # helps less": read from the committed study (full size whatever the smoke switch)
    gain, from_action, from_bonus = probe["study_gains"]
    assert gain > 0 and from_action > gain / 2 and 0 < from_bonus < from_action


def test_eqb_value_is_the_maximum_of_the_meta_policy_objective():
    from toytree import meta_policy

    w_best, v_best = meta_policy.brute_force_meta_value(0.7, -0.4, 0.5)
    assert v_best == pytest.approx(float(recipes.eqb_value(-0.4, 0.7, 0.5)), abs=1e-8)
    assert w_best == pytest.approx(float(recipes.eqb_mixing_weight(-0.4, 0.7, 0.5)), abs=1e-5)


def test_notebook_4_shaky_hands_slip_rate_and_curves():
    _, probe = executed("04_shaky_hands")
    tree = TreeMDP(branching=10, depth=6, shaky=0.2, parent_action=True)
    expected = 0.2 * (1 - 1 / tree.n_actions)
    standard_error = np.sqrt(expected * (1 - expected) / probe["steps"])
    assert abs(probe["slip_rate"] - expected) < 4 * standard_error
    assert probe["shaky"] == [0.0, 0.2]
    base = config_of(probe["config"])
    for method, values in probe["plateau"].items():
        curves = learning_curves(base, method, range(probe["seeds"]))
        tail = max(1, round(0.1 * curves.shape[1]))
        np.testing.assert_allclose(values, curves[:, -tail:].mean(axis=1), rtol=1e-12)
    means = {m: np.mean(v) for m, v in probe["plateau"].items()}
    assert probe["holds"] == (means["bc"] < min(means["erb"], means["erb+eqb"]))
    # the claim's second line: the same check with a leaf that ends the episode
    terminal = base.with_(absorbing_leaf=False)
    for method, value in probe["leaf_plateau"].items():
        curves = learning_curves(terminal, method, range(probe["seeds"]))
        tail = max(1, round(0.1 * curves.shape[1]))
        assert value == pytest.approx(curves[:, -tail:].mean(), rel=1e-12)
    leaf = probe["leaf_plateau"]
    assert probe["holds_terminal"] == (leaf["bc"] < min(leaf["erb"], leaf["erb+eqb"]))
    # "P(climb back | off the path)": the package's policy at seed 0's last iteration
    off_path = tree.first_node[1 : base.depth] + 1
    for method, climb in probe["climbs"].items():
        snapshot = train(base, method, seed=0, snapshot_iterations=(base.iterations,))
        policy = snapshot.snapshots[base.iterations].policy(off_path)[:, base.branching]
        np.testing.assert_allclose(climb, policy, rtol=1e-12)


def test_notebook_4_try_this_2_solution_says_what_its_curves_show():
    """The solution's sentences: MaxEntIRL near 0.14 over the first 50 iterations (0.29 at 100,
    0.68 at 300), ERB+EQB's and ERB's mean curves pass BC's at 28 and 43 and stay ahead."""
    from toytree import ToyConfig, course_curves

    base = ToyConfig(
        shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300, eval_episodes=100
    )
    mean = {
        m: course_curves.curves(base, m, 5).mean(axis=0)
        for m in ("bc", "maxentirl", "erb", "erb+eqb")
    }
    maxentirl = mean["maxentirl"]
    assert round(float(maxentirl[50]), 2) == 0.14 and maxentirl[:51].max() < 0.17
    assert [round(float(maxentirl[k]), 2) for k in (100, 300)] == [0.29, 0.68]
    for method, crossing in (("erb+eqb", 28), ("erb", 43)):
        ahead = mean[method] > mean["bc"]
        assert int(ahead.argmax()) == crossing and ahead[crossing:].all()


def test_notebook_5_gains_are_the_package_s():
    _, probe = executed("05_branching")
    base = config_of(probe["config"])
    for b, gains in probe["gains"].items():
        config = base.with_(branching=int(b))
        final = {
            m: learning_curves(config, m, range(probe["seeds"]))[:, -1].mean()
            for m in ("maxentirl", "erb")
        }
        assert gains["erb"] == pytest.approx(
            final["erb"] - final["maxentirl"], rel=1e-12, abs=1e-12
        )
    # the mean over iterations, the first iteration of the mean curve at half of the expert's,
    # and the branching factors where ERB+EQB is below ERB, as the package computes them
    for b, areas in probe["areas"].items():
        config = base.with_(branching=int(b))
        runs = {m: learning_curves(config, m, range(probe["seeds"])) for m in areas}
        for method, curves in runs.items():
            assert areas[method] == pytest.approx(curves.mean(), rel=1e-12)
            half = first_at_or_above(curves.mean(0, keepdims=True), 0.5 * base.depth)[0]
            shown = probe["halfway"][b][method]
            assert (np.isnan(half) and np.isnan(shown)) or half == shown
    behind = [int(b) for b, a in probe["areas"].items() if a["erb+eqb"] < a["erb"]]
    assert probe["eqb_behind"] == behind


def test_notebook_6_uses_the_shared_recipes_and_runs_the_live_loop():
    _, probe = executed("06_mujoco")
    assert probe["shared"] == [True, True]
    shipped = (ROOT / "experts" / "InvertedDoublePendulum-v5" / "demos.npz").exists()
    if shipped:
        assert probe["live_rows"] == {
            "none": probe["live_iterations"],
            "erb+eqb": probe["live_iterations"],
        }
    else:
        assert probe["live_rows"] == {}


def test_notebook_7_shows_the_committed_results_and_reruns_them_at_smoke_size():
    """Every number of the fast path is the committed files' (read here without the
    notebook's parsers where the files allow), and every recompute cell ran."""
    _, probe = executed("07_paper_reproduced")
    from mujoco_exp.report import stays_fraction
    from mujoco_exp.results import first_reach, load_groups
    from toytree.claims import ClaimChecker, auc, plateau, t90
    from toytree.experiments import SHAKY_METHODS, read_curves

    results = ROOT / "results"
    curves = read_curves(str(results / "toytree" / "curves.csv"))
    expert = float(curves.depth[0])
    tree = np.array(curves.experiment) == "tree"
    configurations = set(
        zip(
            curves.branching[tree],
            curves.policy_lr[tree],
            np.array(curves.method)[tree],
            strict=True,
        )
    )
    assert len(probe["grid"]) == len(configurations)
    for key, values in probe["grid"].items():
        b, lr, method = key.split(",")
        runs = curves.select(
            experiment="tree", branching=int(b), policy_lr=float(lr), method=method
        )
        np.testing.assert_array_equal(values["t90"], t90(runs, expert))
        np.testing.assert_array_equal(values["auc"], auc(runs, expert))
    assert sorted(probe["plateaus"]) == sorted(SHAKY_METHODS)
    for method, values in probe["plateaus"].items():
        np.testing.assert_array_equal(
            values, plateau(curves.select(experiment="shaky", method=method))
        )
    # the diagnosis's returns are the lines of the committed file
    diagnosis = (results / "toytree" / "shaky_hands_diagnosis.txt").read_text().splitlines()
    assert sorted(probe["diagnosis"]) == ["bc", "erb", "erb+eqb", "maxentirl"]
    for method, returns in probe["diagnosis"].items():
        (early, a), (late, b) = sorted((int(k), v) for k, v in returns.items())
        assert f"{method}: true return {a:.2f} at iteration {early}, {b:.2f} at {late}" in diagnosis
    # claims.txt's verdicts are the claims checked on curves.csv, and its summary line agrees
    assert probe["claims"] == [[c.key, c.passed] for c in ClaimChecker(curves).all()]
    passed, total = probe["claims_summary"]
    claims_lines = (results / "toytree" / "claims.txt").read_text().strip().splitlines()
    assert claims_lines[-1] == f"{passed} of {total} claims PASS"
    assert total == len(probe["claims"]) and passed == sum(p for _, p in probe["claims"])
    assert probe["claims_consistent"] is True
    # Hopper: our iterations to each level from the committed runs, the paper's from README.md
    groups = load_groups([str(results / "mujoco" / "Hopper-v5-fixed")])
    assert sorted(probe["hopper_ours"]) == sorted(g.bootstrap for g in groups)
    for g in groups:
        for level, (first, last) in probe["hopper_ours"][g.bootstrap].items():
            expected = first_reach(g.det.mean(0), float(level) * g.expert)
            assert last == g.det.shape[1]
            assert first == expected or (np.isnan(first) and np.isnan(expected))
    readme = (ROOT / "README.md").read_text().splitlines()
    header = next(line for line in readme if "50% paper" in line)
    columns = [c.strip() for c in header.strip("|").split("|")]
    labels = {"none": "MaxEntIRL", "erb": "MaxEntIRL + ERB", "erb+eqb": "MaxEntIRL + ERB + EQB"}
    for bootstrap, levels in probe["hopper_paper"].items():  # the headline table's Hopper rows
        start = readme.index(header)
        row = next(
            line
            for line in readme[start:]
            if line.startswith(f"| Hopper-v5 | {labels[bootstrap]} |")
        )
        cells = [c.strip() for c in row.strip("|").split("|")]
        for level, (first, last) in levels.items():
            cell = cells[columns.index(f"{float(level):.0%} paper")]
            assert cell == (f"> {last}" if np.isnan(first) else f"{first:g}")
    # the stability study, cut to the iterations the notebook saw (runs may still be running)
    stability = load_groups([str(results / "mujoco" / "Hopper-v5-eqb-stability")])
    assert sorted(probe["stability"]) == sorted(g.method for g in stability)
    for g in stability:
        shown = probe["stability"][g.method]
        det = g.det[:, : shown["iterations"]]
        assert det.shape[1] == shown["iterations"]
        np.testing.assert_array_equal(shown["first"], [first_reach(c, 0.9 * g.expert) for c in det])
        np.testing.assert_array_equal(
            shown["stays"], [stays_fraction(c, 0.9 * g.expert) for c in det]
        )
    # studies not run yet: a queue.txt and no run with a finished iteration
    studies = [p for p in (results / "mujoco").iterdir() if (p / "queue.txt").exists()]
    assert probe["not_run"] == sorted(
        p.name
        for p in studies
        if not any(len(m.read_text().splitlines()) > 1 for m in p.rglob("metrics.csv"))
    )
    # smoke mode runs every recompute cell at the smoke size
    recomputed = probe["recomputed"]
    assert recomputed["tree"] > 0 and recomputed["shaky"] > 0
    assert recomputed["claims"] == total
    assert recomputed["hopper"] == {"runs": len(groups), "errors": []}
    assert recomputed["stability"] == {"runs": 2, "errors": []}


def test_a_students_own_pyplot_figure_still_shows_after_the_course_helpers():
    """The helpers draw on plain Figure objects and leave the kernel's inline backend alone."""
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_code_cell(
            "from toytree import ToyConfig, course, plots\n"
            "fig, caption = plots.comparison_drawing(ToyConfig(iterations=3), ['erb'], 1, 't')\n"
            "course.show(fig)"
        ),
        nbformat.v4.new_code_cell("import matplotlib.pyplot as plt\nplt.plot([1, 2])\nplt.show()"),
    ]
    NotebookClient(notebook, timeout=120, kernel_name="python3").execute()
    assert any("image/png" in out.get("data", {}) for out in notebook.cells[0].outputs)
    assert any("image/png" in out.get("data", {}) for out in notebook.cells[1].outputs)


@pytest.mark.parametrize("name", NAMES)
def test_saving_a_notebook_rewrites_nothing(name):
    """Opening and saving a paired notebook (what JupyterLab does through jupytext) writes the
    same .py back: no version stamps that would show in git as changes nobody made."""
    source = (NOTEBOOKS / f"{name}.py").read_text()
    assert jupytext.writes(jupytext.reads(source, fmt="py:percent"), fmt="py:percent") == source
    assert "jupytext_version:" not in source
