"""The "Try this" solutions of notebooks 6 and 7 quote committed results: these tests check that
the files they cite say so, or recompute the numbers from those files (the toy notebooks' are in
test_try_this.py)."""

from __future__ import annotations

import re

from tests.helpers.course_build import ROOT
from tests.helpers.try_this import assert_quoted


def test_notebook_6_solutions_quote_the_committed_results_and_the_defaults():
    from mujoco_exp.config import IRLConfig

    nb = "06_mujoco"
    mujoco = ROOT / "results" / "mujoco"
    cited = {
        "InvertedDoublePendulum-v5-smoke/README.md": ["9359.6", "3765, 7497, 7498", "33-39"],
        "Hopper-v5-fixed/report/report.md": [
            "41, > 60, 54, > 60, 18",
            "30, > 60, 23, > 60, 13",
            "| 4, 2, 4, 4, 4 |",
            "| 5, 3, 4, 8, 6 |",
            "1765 (55%)",
            "1968 (61%)",
            "2400 (75%)",
        ],
        "Hopper-v5-eqb-stability/README.md": ["20% (347, 944)", "22% (388, 1001)", "59%"],
    }
    for path, numbers in cited.items():
        text = (mujoco / path).read_text()
        assert all(n in text for n in numbers), (path, [n for n in numbers if n not in text])
        item = 1 if path.startswith("InvertedDoublePendulum") else 2
        assert_quoted(nb, item, f"results/mujoco/{path.split('/')[0]}")
    # the Hopper numbers, as the solution quotes them from the report
    assert_quoted(
        nb,
        2,
        "(iterations 4, 2, 4, 4 and 4)",
        "(at 41, 54 and 18)",
        "(at 30, 23 and 13)",
        "(5, 3, 4, 8, 6)",
        "MaxEntIRL is at 55% of the expert, ERB at 61% and ERB+EQB at 75%",
    )
    # the smoke check's numbers, as the solution quotes them, are its runs' own
    assert_quoted(nb, 1, "(3765, 7497, 7498)", "at 33-39")
    from mujoco_exp.results import load_groups

    smoke = {
        g.bootstrap: g.det[0].round().astype(int).tolist()
        for g in load_groups([str(mujoco / "InvertedDoublePendulum-v5-smoke")])
    }
    assert smoke["erb+eqb"][3:] == [3765, 7497, 7498]
    assert (min(smoke["none"]), max(smoke["none"])) == (33, 39)
    assert_quoted(nb, 3, "results/mujoco/Hopper-v5-eqb-stability/README.md", "alpha-expert-0.2")

    defaults = IRLConfig()
    assert_quoted(
        nb,
        4,
        f"`--expert-fraction` ({defaults.expert_fraction})",
        f"`--alpha-expert` ({defaults.alpha_expert})",
        f"`--iterations` ({defaults.iterations})",
        f"`--sac-steps` ({defaults.sac_steps} per",
        f"`--learner-episodes` ({defaults.learner_episodes})",
        f"`--expert-episodes` ({defaults.expert_episodes})",
        f"`--horizon` ({defaults.horizon})",
        f"`--alpha` ({defaults.alpha})",
        f"`--lr` ({defaults.lr})",
        f"`--batch-size` ({defaults.batch_size})",
        f"`--gamma` ({defaults.gamma})",
        f"`--tau` ({defaults.tau})",
        f"`--reward-lr` ({defaults.reward_lr})",
        f"`--reward-clamp` ({defaults.reward_clamp:g})",
    )


def hopper_sentences(budget: int | None) -> dict:
    """Section 4 of notebook 7 on the committed Hopper runs cut to ``budget`` iterations: per
    level, ERB+EQB's first iteration at it and speed-up over MaxEntIRL; how many of the
    method pairs' orders agree with the paper's, and each pair's (the paper's, ours) by
    (level, first, second); each method's first iteration at each level; and where each run
    ends."""
    import contextlib

    from mujoco_exp import headline, results

    with contextlib.chdir(ROOT):
        groups = results.load_groups(
            [str(ROOT / "results" / "mujoco" / "Hopper-v5-fixed")], iterations=budget
        )
    by = {g.bootstrap: g for g in groups}
    orders = headline.paper_order(groups)
    ends = {}  # the mean over seeds of each run's last FINAL_WINDOW iterations, and its share
    for b, g in by.items():
        end = float(g.det[:, -results.FINAL_WINDOW :].mean())
        ends[b] = (end, end / g.expert)
    return {
        "first": [results.fmt_iters(*x) for x in results.level_firsts(by["erb+eqb"]).values()],
        "speedup": [o.our_speedup for o in orders],
        "paper_speedup": [o.paper_speedup for o in orders],
        "counts": headline.agreement(orders),
        "pairs": {(o.level, *pair): v for o in orders for pair, v in o.pairs.items()},
        "firsts": {b: results.level_firsts(g) for b, g in by.items()},
        "ends": ends,
    }


def test_notebook_7_solutions_quote_the_committed_results():
    """Item 1 quotes the committed claims' verdicts (the rerun that reproduces them is the
    notebook's recompute cells, about a minute of the toy at full size: not rerun here); item 2
    the Hopper comparison at a 30-iteration budget, recomputed from the committed runs as
    section 4 computes it; item 3 the committed sensitivity table and claims report."""
    from toytree import reproduction

    nb = "07_paper_reproduced"
    toy = ROOT / "results" / "toytree"
    claims = reproduction.parse_claims((toy / "claims.txt").read_text())
    verdicts = ", ".join(f"({c.key}) {'PASS' if c.passed else 'FAIL'}" for c in claims.claims)
    assert_quoted(
        nb, 1, verdicts, f"{claims.passed} of {claims.total} claims PASS", "5.0e-07", "0.0e+00"
    )

    budget = 30
    full, cut = hopper_sentences(None), hopper_sentences(budget)
    assert full["first"] == cut["first"] and full["speedup"] != cut["speedup"]
    # "no order changes ... but only just": ERB reaches 50% on the last iteration kept
    told = {k: ours is not None for k, (_, ours) in full["pairs"].items()}
    assert {k: ours is not None for k, (_, ours) in cut["pairs"].items()} == told
    erb_at_50 = [full["firsts"][b][0.5][0] for b in ("erb", "none")]
    assert erb_at_50[0] == budget < erb_at_50[1]
    ends = {b: value for b, (value, _) in cut["ends"].items()}
    assert ends["erb+eqb"] < ends["none"] < ends["erb"]  # "behind both here"
    for ahead in (full, hopper_sentences(10)):  # "ahead of both at 10 iterations and at 60"
        assert all(ahead["ends"]["erb+eqb"][0] > ahead["ends"][b][0] for b in ("none", "erb"))
    listed_three = "{}, {} and {}".format
    names = {"none": "MaxEntIRL", "erb": "ERB", "erb+eqb": "ERB+EQB"}
    paper_up = full["paper_speedup"]
    assert paper_up[2].startswith("> ")
    assert_quoted(
        nb,
        2,
        f"iterations={budget})",
        f"iterations {listed_three(*full['first'])} at either budget",
        f"the {sum(full['counts'].values())} comparisons, ours agree with the paper's order in "
        f"{full['counts']['agree']}, disagree in {full['counts']['disagree']} and cannot tell in "
        f"{full['counts']['cannot tell']} over 60 iterations",
        f"over 30 they agree in {cut['counts']['agree']} and cannot tell in "
        f"{cut['counts']['cannot tell']}",
        f"gets to 50% at iteration {erb_at_50[0]:.0f}, the last one kept, and MaxEntIRL's at "
        f"{erb_at_50[1]:.0f}, after the cut",
        f"it is {listed_three(*full['speedup'])} over 60 iterations",
        f"it becomes {listed_three(*cut['speedup'])} over {budget}",
        f"the paper's: {paper_up[0]}, {paper_up[1]} and more than {paper_up[2][2:]}",
        *(f"{names[b]} at {value:.0f} ({share:.0%}" for b, (value, share) in cut["ends"].items()),
    )

    rows = (toy / "sensitivity.txt").read_text().strip().splitlines()[1:]
    assert {row.split()[-4] for row in rows} == {"FAIL"}  # the (a) column
    a = next(c for c in claims.claims if c.key == "a")
    quoted = [f"all {len(rows)} settings", f"each of the {len(rows) - 1} alternatives"]
    for line in a.measured:
        found = re.search(
            r"T90 erb\+eqb (\d+) .*, erb (\d+) .*T90 ratio erb / erb\+eqb = ([\d.]+)", line
        )
        quoted += [f"{found[2]} against {found[1]}", f"{found[3]} times as many"]
    for line in next(c for c in claims.claims if c.key == "b").measured:
        if line.startswith("b="):
            quoted.append(re.search(r"at eta_pi 0\.0001: ([\d.]+)", line)[1])
    assert_quoted(nb, 3, *quoted)
