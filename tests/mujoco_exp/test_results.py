"""mujoco_exp.results: first iterations at a level and their order, the paper's numbers, and
the paper's order of the methods beside ours (``headline.paper_order``)."""

from __future__ import annotations

import math

import numpy as np

from mujoco_exp import results
from mujoco_exp.headline import agreement, paper_order
from mujoco_exp.results import Group, ahead_of, fmt_iters

NEVER = math.nan


def test_never_is_nan_shown_and_ordered_with_the_iterations_run():
    assert fmt_iters(84.0, 200) == "84" and fmt_iters(NEVER, 60) == "> 60"
    assert ahead_of(4, 40, 7, 40) is True and ahead_of(7, 40, 4, 40) is False
    assert ahead_of(4, 40, 4, 60) is None
    assert ahead_of(4, 40, NEVER, 60) is True and ahead_of(NEVER, 60, 4, 40) is False
    assert ahead_of(60, 60, NEVER, 60) is True  # 60 < "more than 60"
    assert ahead_of(70, 100, NEVER, 60) is None  # 70 against 61, 62, ...: unknown
    assert ahead_of(NEVER, 60, 70, 100) is None
    assert ahead_of(NEVER, 60, NEVER, 200) is None


def test_the_paper_iterations_are_its_tables_with_the_iterations_it_ran():
    hopper = results.paper_iterations("Hopper-v5")
    assert sorted(hopper) == ["erb", "erb+eqb", "none"]
    assert hopper["erb+eqb"] == {0.5: (4.0, 4), 0.7: (7.0, 7), 0.9: (19.0, 19)}
    assert hopper["none"][0.5] == (84.0, 200)
    first, run = hopper["none"][0.9]  # the paper's "> 200"
    assert math.isnan(first) and run == 200 and fmt_iters(first, run) == "> 200"
    assert results.paper_iterations("InvertedPendulum-v5") == {}


def group(bootstrap: str, curve: list[float]) -> Group:
    det = np.array([curve])
    return Group("Hopper-v5", f"maxentirl/{bootstrap}", bootstrap, [0], det, det, 1.0, {})


def test_the_paper_order_beside_ours_level_by_level():
    groups = [  # 10 iterations, the expert at 1: the first iterations at 50, 70 and 90%
        group("none", [0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]),  # 3, > 10, > 10
        group("erb", [0, 0, 0, 0, 0.5, 0.5, 0.5, 0.7, 0.7, 0.7]),  # 5, 8, > 10
        group("erb+eqb", [0, 0.5, 0.7, 0.9, 0.9, 0.9, 0.9, 0.9, 0.9, 0.9]),  # 2, 3, 4
    ]
    assert results.level_firsts(groups[2]) == {0.5: (2.0, 10), 0.7: (3.0, 10), 0.9: (4.0, 10)}
    half, seventy, ninety = paper_order(groups)
    assert (half.paper_speedup, half.our_speedup) == ("21.00x", "1.50x")
    assert (seventy.paper_speedup, seventy.our_speedup) == ("18.00x", "> 3.33x")
    assert (ninety.paper_speedup, ninety.our_speedup) == ("> 10.53x", "> 2.50x")
    assert half.pairs[("erb", "none")] == (True, False)  # ours: MaxEntIRL at 3, ERB at 5
    assert ninety.pairs[("erb", "none")] == (True, None)  # ours: neither within 10
    assert agreement([half, seventy, ninety]) == {"agree": 7, "disagree": 1, "cannot tell": 1}


def test_groups_come_in_the_order_of_the_bootstraps_sqil_last(tmp_path):
    """A study folder holding SQIL runs beside the headline's loads (it once raised KeyError)."""
    import json
    import shutil
    from pathlib import Path

    source = Path(__file__).parents[2] / "results" / "mujoco" / "Hopper-v5-fixed" / "erb+eqb"
    for bootstrap in ("sqil", "erb+eqb", "none"):
        run = tmp_path / bootstrap / "seed0"
        run.mkdir(parents=True)
        shutil.copy(source / "seed0" / "metrics.csv", run / "metrics.csv")
        config = json.loads((source / "seed0" / "config.json").read_text())
        (run / "config.json").write_text(json.dumps({**config, "bootstrap": bootstrap}))
    groups = results.load_groups([str(tmp_path)])
    assert [g.bootstrap for g in groups] == ["none", "erb+eqb", "sqil"]
