"""The notebooks' sentences that hold only at full size, checked at full size.

Every sentence of a course notebook that states a result is either printed beside it, computed
in the next or the previous cell, or asserted here. ``tests/course/test_notebooks.py`` runs the
notebooks at the smoke size, where most of those numbers mean nothing; this file recomputes
them with the package at each notebook's full-size settings (the ``full`` of its
``course.sized(full, smoke)`` calls: configuration, seeds, iterations, slider positions) and
asserts what the sentence says: orders, signs and comparisons, not exact floats. Each test
quotes the sentence it checks. The curves come from ``toytree.course_curves``'s cache, which
``tests/course/test_try_this.py`` shares when both run in one session.
"""

from __future__ import annotations

import csv
import functools
import os
import re
from pathlib import Path

import numpy as np
import pytest

from tests.helpers.course_build import ROOT
from toytree import ToyConfig, TreeMDP, course_curves, reproduction, soft_value_iteration, train
from toytree.claims import plateau
from toytree.levels import first_at_or_above

SEEDS = 5  # every notebook's course.sized(5, 2)


def curves(config: ToyConfig, method: str) -> np.ndarray:
    return course_curves.curves(config, method, SEEDS)


def final(config: ToyConfig, method: str) -> float:
    return float(curves(config, method)[:, -1].mean())


def snapshots(config: ToyConfig, method: str, iterations) -> dict:
    return train(config, method, seed=0, snapshot_iterations=tuple(iterations)).snapshots


def left_gap(snapshot, nodes) -> np.ndarray:
    """Q(left) minus the best other action's Q, at each of ``nodes``."""
    q = snapshot.values("q", nodes)
    return q[:, 0] - q[:, 1:].max(axis=1)


def critic_left(snapshot, nodes) -> np.ndarray:
    """The softmax of the critic's Q at ``nodes``, probability of the leftmost action."""
    q = snapshot.values("q", nodes)
    q = np.exp(q - q.max(axis=1, keepdims=True))
    return q[:, 0] / q.sum(axis=1)


def is_prefix(levels: np.ndarray) -> bool:
    """True when ``levels`` are 0, 1, ..., k: from the root down, without a gap."""
    return list(levels) == list(range(len(levels)))


# ---- 01_irl_on_a_tree ---------------------------------------------------------------------


def test_notebook_1_the_small_tree_lights_up_from_the_root_down():
    """Checks "the gap between left and the other actions is largest at the root and smallest at the
    last level, and the policy ... goes left at the top first"; "its critic should be close to
    it" (soft value iteration)."""
    config = ToyConfig(branching=3, depth=4, iterations=200)
    small = TreeMDP(branching=3, depth=4)
    path = small.first_node[: small.depth]
    shown = sorted({int(i) for i in np.linspace(0, config.iterations, 11)})
    snaps = snapshots(config, "maxentirl", shown)
    for i in shown[2:]:  # from iteration 40 on, the notebook prints
        gap = left_gap(snaps[i], path)
        assert gap.argmax() == 0 and gap.argmin() == small.depth - 1 and gap.max() > 0, (i, gap)
    crossing = [
        next((i for i in shown if snaps[i].policy(path)[k, 0] > 0.5), np.inf)
        for k in range(small.depth)
    ]
    assert np.isfinite(crossing[0]) and crossing == sorted(crossing), crossing

    last = snaps[config.iterations]
    reward = last.values("reward", np.arange(small.n_internal))
    exact = soft_value_iteration(small, reward=reward)
    assert np.abs(last.values("q", path)[:, 0] - exact.q[path, 0]).max() < 0.15


def test_notebook_1_maxentirl_is_slow_on_the_paper_s_tree_and_its_critic_leads():
    """Checks "the critic learns the value of the path from the top, and the policy follows it";
    "Plain MaxEntIRL on the paper's tree is slow: ... well under half of it at full size, and
    its policy has moved from uniform only at the top of the path"."""
    config = ToyConfig(iterations=300)
    tree = TreeMDP(branching=10, depth=6)
    path = tree.first_node[: tree.depth]
    result = train(config, "maxentirl", seed=0, snapshot_iterations=(config.iterations,))
    snapshot = result.snapshots[config.iterations]
    assert result.returns[-1] < 0.5 * tree.depth
    policy, critic = snapshot.policy(path)[:, 0], critic_left(snapshot, path)
    policy_moved = np.flatnonzero(policy > 1 / tree.branching + 0.01)
    critic_moved = np.flatnonzero(critic > 1 / tree.branching + 0.01)
    assert len(policy_moved) > 0 and is_prefix(policy_moved) and tree.depth - 1 not in policy_moved
    assert is_prefix(critic_moved) and set(policy_moved) <= set(critic_moved)
    assert np.all(critic[policy_moved] > policy[policy_moved])


def test_notebook_1_dqn_walks_the_whole_path_within_the_learner_s_budget():
    """Checks "The lines above say whether DQN got there within the budget ... At full size it
    does" (about 20 s: the notebook's DQN run, seed 0, 18,000 steps)."""
    pytest.importorskip("stable_baselines3")
    from toytree.off_the_shelf import dqn_true_reward_curve, learner_env_steps

    config = ToyConfig(iterations=300)
    dqn = dqn_true_reward_curve(config, steps=learner_env_steps(config), seed=0, evaluations=6)
    assert (dqn.returns >= config.depth).any(), dqn.returns


# ---- 02_erb -------------------------------------------------------------------------------


def test_notebook_2_maxentirl_crawls_and_erb_moves_every_level_at_once():
    """Checks "in this notebook's budget it does not reach half of the expert's return"; "Q(s, left)
    rises along the whole path at once, and the policy step pulls the policy left at every
    level of the path in parallel, the last level slowest. MaxEntIRL has to wait"."""
    base = ToyConfig(iterations=300)
    assert np.isnan(first_at_or_above(curves(base, "maxentirl"), 0.5 * base.depth)).all()
    path = TreeMDP().first_node[: base.depth]
    early = (base.iterations // 30, base.iterations // 6)  # 10 and 50, as the notebook
    erb, maxent = snapshots(base, "erb", early), snapshots(base, "maxentirl", early)
    assert (left_gap(erb[early[0]], path) > 0).all()
    for i in early:
        assert (left_gap(maxent[i], path) > 0).sum() <= 1
    uniform = 1 / base.branching
    erb_left, maxent_left = erb[early[1]].policy(path)[:, 0], maxent[early[1]].policy(path)[:, 0]
    assert (erb_left[:-1] > uniform + 0.05).all() and erb_left[-1] == erb_left.min()
    assert not (maxent_left > uniform + 0.05).any()


def test_notebook_2_expert_rows_only_is_the_fastest_fraction_on_the_tree():
    """Checks "a batch of expert transitions only is not worse: it is the fastest and ends
    highest"."""
    base = ToyConfig(iterations=300)
    fractions = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0]
    runs = {f: curves(base.with_(expert_fraction=f), "erb") for f in fractions}
    half = {f: first_at_or_above(r, 0.5 * base.depth) for f, r in runs.items()}
    at_half = {f: np.inf if np.isnan(h).any() else h.mean() for f, h in half.items()}
    assert min(fractions, key=at_half.get) == 1.0
    assert max(fractions, key=lambda f: runs[f][:, -1].mean()) == 1.0


# ---- 03_eqb -------------------------------------------------------------------------------

ETAS = [float(f"{10 ** (-4 + 0.5 * k):.6g}") for k in range(7)]  # the full slider's positions


def test_notebook_3_eqb_helps_most_when_the_policy_is_slow():
    """Checks "when EQB helps most: when the policy is slow"."""
    base = ToyConfig(iterations=300)
    advantage = {
        eta: final(base.with_(policy_lr=eta), "erb+eqb") - final(base.with_(policy_lr=eta), "erb")
        for eta in ETAS
    }
    assert max(advantage, key=advantage.get) == min(ETAS)
    assert advantage[min(ETAS)] > 0


def test_notebook_3_at_the_slow_end_eqb_s_critic_rises_and_pulls_the_policy():
    """Checks "At the slow end ERB is far from the expert at the end of the run ... the values it
    learns along the path stay lower than ERB+EQB's ... pulls the slow policy further left,
    from the top of the path down ... at the last level ... EQB changes nothing"."""
    slow = ToyConfig(iterations=300, policy_lr=1e-4)
    path = TreeMDP().first_node[: slow.depth]
    assert final(slow, "erb") < slow.depth / 6
    inside = {
        m: snapshots(slow, m, (slow.iterations,))[slow.iterations] for m in ("erb", "erb+eqb")
    }
    q = {m: s.values("q", path)[:, 0] for m, s in inside.items()}
    left = {m: s.policy(path)[:, 0] for m, s in inside.items()}
    higher = np.flatnonzero(q["erb+eqb"] > q["erb"] + 0.01)
    assert higher.tolist() == list(range(slow.depth - 1))
    further = np.flatnonzero(left["erb+eqb"] > left["erb"] + 0.01)
    assert len(further) >= 2 and is_prefix(further)
    assert abs(left["erb+eqb"][-1] - left["erb"][-1]) < 0.01


def test_notebook_3_each_ablation_keeps_part_of_eqb_s_gain_on_the_tree():
    """Checks "the expert's next action does most of the work at the slow policy, where EQB
    matters most; the bonus alone helps less" and "the bonus without a'_E (sac-plus-bonus) and
    the soft maximum without its bonus (hard-max, minus-log2) each keep part of EQB's gain, and
    the expert's action keeps most of it" (eta_pi = 1e-4, the committed eqb_study.csv; the same
    at any notebook size, checked here because the notebook prints it as True or False)."""
    study = {}
    with open(ROOT / "results" / "toytree" / "eqb_study.csv", newline="") as f:
        for row in csv.DictReader(f):
            key = (int(row["branching"]), float(row["policy_lr"]), row["variant"])
            study.setdefault(key, []).append(float(row["auc"]))
    area = {k: np.mean(a) for k, a in study.items()}
    for b in (10, 15):
        gains = {eta: area[b, eta, "paper"] - area[b, eta, "erb"] for eta in (1e-4, 1e-3, 1e-2)}
        assert max(gains, key=gains.get) == 1e-4 and gains[1e-4] > 0, (b, gains)
        kept = {
            v: (area[b, 1e-4, v] - area[b, 1e-4, "erb"]) / gains[1e-4]
            for v in ("hard-max", "minus-log2", "sac-plus-bonus")
        }
        assert all(0 < k < 1 for k in kept.values()), (b, kept)
        assert kept["hard-max"] > 0.5 and kept["hard-max"] == max(kept.values()), (b, kept)


# ---- 04_shaky_hands -----------------------------------------------------------------------

SHAKY = ToyConfig(shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300, eval_episodes=100)


def test_notebook_4_off_the_path_the_irl_critics_find_the_way_back():
    """Checks "BC never trained on such a state, so its policy there is still uniform"; "the IRL
    learners visit such states in their own rollouts, as far down the path as their policies
    get"; "its critic can find out that climbing back is worth something"."""
    tree = TreeMDP(branching=10, depth=6, shaky=0.2, parent_action=True)
    off_path = tree.first_node[1 : tree.depth] + 1
    up = tree.branching
    for method in ("bc", "maxentirl", "erb", "erb+eqb"):
        snapshot = snapshots(SHAKY, method, (SHAKY.iterations,))[SHAKY.iterations]
        q = snapshot.values("q", off_path)
        prefers = q[:, up] > np.delete(q, up, axis=1).max(axis=1)
        visited = np.isin(off_path, snapshot.nodes)
        if method == "bc":
            assert not visited.any()
            np.testing.assert_allclose(snapshot.policy(off_path)[:, up], 1 / tree.n_actions)
        elif method == "maxentirl":  # its policy is still near uniform: it visits the top only
            assert visited[0] and not visited.all()
        else:
            assert visited.all() and prefers.all(), (method, visited, prefers)


def test_notebook_4_a_terminal_leaf_makes_erb_stop_short_of_the_last_reward():
    """Checks "If it does (absorbing_leaf=False), the IRL learners stop short of the last reward ...
    climbing back up at the last path node is worth more than finishing": ERB on the
    notebook's budget, with its own critic, against the absorbing leaf."""
    tree = TreeMDP(branching=10, depth=6, shaky=0.2, parent_action=True)
    last, up = tree.first_node[tree.depth - 1], tree.branching
    for config, finishes in ((SHAKY, True), (SHAKY.with_(absorbing_leaf=False), False)):
        snapshot = snapshots(config, "erb", (config.iterations,))[config.iterations]
        q_left, q_up = snapshot.values("q", [last])[0, [0, up]]
        assert (q_left > q_up) == finishes
        assert (snapshot.policy([last])[0, 0] > 0.9) == finishes


def test_notebook_4_the_diagnosis_soft_and_hard_optima_at_the_last_path_node():
    """Checks "under their own learned reward climbing back up at the last path node is worth more
    than finishing (the soft optimum). For ERB and ERB+EQB the hard optimum still goes down;
    ... even [MaxEntIRL's] hard optimum climbs back" (the committed diagnosis)."""
    text = (ROOT / "results" / "toytree" / "shaky_hands_diagnosis.txt").read_text()
    optima = reproduction.parse_diagnosis_optima(text)
    assert sorted(optima) == ["erb", "erb+eqb", "maxentirl"]
    for method, by_alpha in optima.items():
        soft, hard = by_alpha[1.0], by_alpha[min(by_alpha)]
        assert soft[1] > soft[0], method
        assert (hard[1] > hard[0]) == (method == "maxentirl"), method


def test_notebook_4_bc_copies_the_path_without_slips_and_loses_most_with_them():
    """Checks "At 0 there is no covariate shift: BC only has to copy six actions and does"; "whether
    the IRL learners ... lose less" (the slider's ends, 0 and 0.4); and the claim the notebook
    checks, BC plateauing below ERB and ERB+EQB at 0.2."""
    calm, shakiest = SHAKY.with_(shaky=0.0), SHAKY.with_(shaky=0.4)
    assert final(calm, "bc") > 0.98 * SHAKY.depth
    loss = {m: final(calm, m) - final(shakiest, m) for m in ("bc", "erb", "erb+eqb")}
    assert loss["bc"] > max(loss["erb"], loss["erb+eqb"]) > 0, loss
    plateaus = {m: plateau(curves(SHAKY, m)).mean() for m in ("bc", "erb", "erb+eqb")}
    assert plateaus["bc"] < min(plateaus["erb"], plateaus["erb+eqb"])


# ---- 05_branching -------------------------------------------------------------------------


def test_notebook_5_maxentirl_falls_off_first_and_furthest():
    """Checks "Watch MaxEntIRL fall off first and furthest": it loses the most final return at every
    step of the slider, b = 2, 3, 5, 10, 15; and the recipes' gain over it grows with b."""
    base = ToyConfig(iterations=300)
    branchings = [2, 3, 5, 10, 15]
    methods = ("maxentirl", "erb", "erb+eqb")
    finals = {b: {m: final(base.with_(branching=b), m) for m in methods} for b in branchings}
    for a, b in zip(branchings, branchings[1:], strict=False):
        drops = {m: finals[a][m] - finals[b][m] for m in methods}
        assert max(drops, key=drops.get) == "maxentirl", (a, b, drops)
    for method in ("erb", "erb+eqb"):
        gains = [finals[b][method] - finals[b]["maxentirl"] for b in branchings]
        assert np.all(np.diff(gains) >= 0), (method, gains)


def test_notebook_5_the_tables_hold_only_the_states_the_learner_visits():
    """Checks "The learner's tables only grow with the states it actually visits" (b = 15)."""
    config = ToyConfig(branching=15, iterations=300)
    snapshot = snapshots(config, "maxentirl", (config.iterations,))[config.iterations]
    assert len(snapshot.nodes) < 0.05 * TreeMDP(branching=15, depth=6).n_internal


def test_notebook_6_a_frozen_reward_makes_eqb_as_fast_and_it_drifts_as_far():
    """Notebook 6 and the study's README: with r(s) frozen at its initialisation the paper's EQB
    reaches 90% of the expert as soon (within one iteration) and its critic loss climbs as the
    learned one's does. With SAC's penalty kept on the policy's action it is as fast, its loss
    climbs a tenth as fast or slower, and it stays less and ends lower. The variants that
    neither diverge nor reach 90% on both seeds keep a flat loss (|slope| <= 0.01)."""
    from mujoco_exp.report import loss_slope, stays_fraction
    from mujoco_exp.results import first_reach, load_groups

    study = ROOT / "results" / "mujoco" / "Hopper-v5-eqb-stability"
    groups = {g.method: g for g in load_groups([str(study)])}
    first = {m: [first_reach(c, 0.9 * g.expert) for c in g.det] for m, g in groups.items()}
    climbs = {m: all(loss_slope(x) > 0.05 for x in g.metrics["loss_q"]) for m, g in groups.items()}
    learned, frozen = "maxentirl/erb+eqb", "maxentirl/erb+eqb [frozen r]"
    assert not np.isnan(first[frozen]).any()
    assert max(first[frozen]) <= max(first[learned]) + 1
    assert climbs[learned] and climbs[frozen]
    kept = "maxentirl/erb+eqb [policy-entropy-kept]"
    slope = {m: np.mean([loss_slope(x) for x in g.metrics["loss_q"]]) for m, g in groups.items()}
    assert not np.isnan(first[kept]).any() and max(first[kept]) <= max(first[learned]) + 1
    assert slope[kept] < 0.1 * slope[learned]
    level = {m: 0.9 * g.expert for m, g in groups.items()}
    stays = {m: np.mean([stays_fraction(c, level[m]) for c in g.det]) for m, g in groups.items()}
    last = {m: g.det[:, -5:].mean() for m, g in groups.items()}
    assert stays[kept] < stays[learned] and last[kept] < last[learned]
    diverged = "maxentirl/erb+eqb [entropy-kept]"
    flat = [m for m, f in first.items() if np.isnan(f).any() and m != diverged]
    assert len(flat) == 5
    assert all(abs(loss_slope(x)) <= 0.01 for m in flat for x in groups[m].metrics["loss_q"])


# ---- issue 32: the sentences a lecturer reads aloud (the notebooks and book/lecture.md) ----


def test_notebook_1_and_the_lecture_dqn_walks_the_path_by_its_first_evaluation():
    """Checks lecture.md (0-10 min): "with the true reward, DQN walks the whole path by its first
    evaluation, at step 3000, at most 500 episodes of 6 steps" (notebook 1's DQN cell)."""
    pytest.importorskip("stable_baselines3")
    from toytree.off_the_shelf import dqn_true_reward_curve, learner_env_steps

    config = ToyConfig(iterations=300)
    dqn = dqn_true_reward_curve(config, steps=learner_env_steps(config), seed=0, evaluations=6)
    assert dqn.steps[0] == 3000 and dqn.returns[0] >= config.depth, (dqn.steps, dqn.returns)
    assert dqn.steps[0] // config.depth == 500


def test_lecture_the_hopper_fraction_study_shows_one_failure_on_one_seed():
    """Checks lecture.md (25-38 min): "Notebook 6's Hopper fraction study shows one such failure,
    on one seed over 30 iterations: with expert rows only (fraction 1) the return ends at 0% of
    the expert's and the critic loss explodes, while fractions 0.25 and 0.75 end at 32-33%. No
    fraction reaches 50% in those 30 iterations, the 0.5 default is in the study's report rather
    than in that cell"."""
    import contextlib

    from mujoco_exp.results import FINAL_WINDOW, load_groups

    with contextlib.chdir(ROOT):
        groups = load_groups([str(ROOT / "results" / "mujoco" / "Hopper-v5-erb-fraction")])
    fraction = {g.method.split("@")[1].split()[0]: g for g in groups}
    assert sorted(fraction) == ["0.25", "0.75", "1"]  # no 0.5 in the cell
    end = {f: np.nanmean(g.det[:, -FINAL_WINDOW:]) / g.expert for f, g in fraction.items()}
    loss = {f: float(np.nanmean(g.metrics["loss_q"][:, -1])) for f, g in fraction.items()}
    for g in groups:
        assert g.det.shape == (1, 30) and np.nanmax(g.det) < 0.5 * g.expert, g.method
    assert round(100 * end["1"]) == 0 and loss["1"] > 1e6 * max(loss["0.25"], loss["0.75"])
    assert all(0.315 <= end[f] < 0.335 for f in ("0.25", "0.75")), end
    report = ROOT / "results" / "mujoco" / "Hopper-v5-erb-fraction" / "report" / "report.md"
    assert "| maxentirl/erb [r(s) mlp] |" in report.read_text()  # the 0.5 default


def test_lecture_closed_form_and_grid_agree_within_2e_6_not_to_every_printed_digit():
    """Checks lecture.md (38-53 min): "closed form and grid agree within 2e-6, the largest gap its
    last line prints: on the printed digits one weight differs in its fifth decimal and one value
    in its sixth" (notebook 3's brute-force cell, the same four rows)."""
    from toytree import meta_policy, recipes

    rows = [(1.3, 2.1, 1.0), (0.0, -3.0, 0.2), (5.0, 5.0, 1.0), (-2.0, 4.0, 2.5)]
    gaps, w_differ, v_differ = [], 0, 0
    for q_policy, q_expert, alpha in rows:
        w_grid, v_grid = meta_policy.brute_force_meta_value(q_policy, q_expert, alpha)
        w = float(recipes.eqb_mixing_weight(q_expert, q_policy, alpha))
        v = float(recipes.eqb_value(q_expert, q_policy, alpha))
        gaps.append(abs(v - v_grid))
        w_differ += f"{w:.5f}" != f"{w_grid:.5f}"
        v_differ += f"{v:.6f}" != f"{v_grid:.6f}"
    assert max(gaps) < 2e-6 and (w_differ, v_differ) == (1, 1), (gaps, w_differ, v_differ)


def test_notebook_3_the_final_return_lead_does_not_shrink_steadily_while_claim_b_does():
    """Checks notebook 3's cell under claim (b) and lecture.md (38-53 min): the lead in final
    return "does not [shrink] steadily: it is smallest at 10^-3 and grows a little after";
    "claim (b) measures the lead in area ... where it does shrink. Both put the largest lead at
    the slowest policy"."""
    from toytree.reproduction import parse_claims

    base = ToyConfig(iterations=300)
    advantage = [
        final(base.with_(policy_lr=eta), "erb+eqb") - final(base.with_(policy_lr=eta), "erb")
        for eta in ETAS
    ]
    assert int(np.argmax(advantage)) == 0 and ETAS[int(np.argmin(advantage))] == 1e-3
    assert advantage[-1] > min(advantage) and advantage[-1] < 0.5 * advantage[0]
    claims = parse_claims((ROOT / "results" / "toytree" / "claims.txt").read_text())
    claim_b = next(c for c in claims.claims if c.key == "b")
    assert claim_b.passed and "0.0001: 0.081" in claim_b.measured[0]


def test_notebook_3_on_hopper_the_paper_s_eqb_reaches_90_and_does_not_stay():
    """Checks notebook 3's soft-maximum cell: "on Hopper the paper's EQB reaches 90% of the expert
    and does not stay there"."""
    import contextlib

    from mujoco_exp.report import stays_fraction
    from mujoco_exp.results import first_reach, load_groups

    with contextlib.chdir(ROOT):
        groups = load_groups([str(ROOT / "results" / "mujoco" / "Hopper-v5-eqb-stability")])
    paper = next(g for g in groups if g.method == "maxentirl/erb+eqb")
    level = 0.9 * paper.expert
    assert not np.isnan([first_reach(c, level) for c in paper.det]).any()
    assert all(stays_fraction(c, level) < 0.6 for c in paper.det)


def test_notebook_4_the_claim_holds_because_of_the_absorbing_leaf():
    """Checks notebook 4's claim cell, its slider text and lecture.md (58-70 min): "with a leaf
    that ends the episode the claim does not hold, so here it holds because of the absorbing
    leaf"; "at shaky 0.2 with a leaf that ends the episode ERB ends below BC"."""
    terminal = SHAKY.with_(absorbing_leaf=False)
    for config, holds in ((SHAKY, True), (terminal, False)):
        plateaus = {m: plateau(curves(config, m)).mean() for m in ("bc", "erb", "erb+eqb")}
        assert (plateaus["bc"] < min(plateaus["erb"], plateaus["erb+eqb"])) == holds, plateaus
    assert plateau(curves(terminal, "erb")).mean() < plateau(curves(terminal, "bc")).mean()


def test_notebook_4_irl_policies_climb_back_only_a_little_more_often_than_uniform():
    """Checks notebook 4: "their critics value climbing back, but their policies climb back only
    a little more often than uniform"; lecture.md: "ERB's and ERB+EQB's are not much higher"."""
    tree = TreeMDP(branching=10, depth=6, shaky=0.2, parent_action=True)
    off_path, up = tree.first_node[1 : tree.depth] + 1, tree.branching
    for method in ("erb", "erb+eqb"):
        snapshot = snapshots(SHAKY, method, (SHAKY.iterations,))[SHAKY.iterations]
        climb = snapshot.policy(off_path)[:, up]
        assert climb.min() > 1 / tree.n_actions - 0.01 and climb.max() < 0.35, (method, climb)


def test_notebook_5_erb_eqb_is_the_slower_recipe_at_the_larger_branching_factors():
    """Checks notebook 5 and lecture.md (70-78 min): "at this eta_pi = 10^-3 ERB+EQB is the slower
    of the two recipes at b = 10 and 15 (below ERB in mean over iterations, and later to half of
    the expert's return)"; "Both recipes still end above MaxEntIRL from b = 3 on, by
    more as b grows; their gain in mean over iterations grows up to b = 10 and then stops";
    "ERB hardly changes between b = 5 and b = 15 while MaxEntIRL collapses"."""
    base = ToyConfig(iterations=300)
    branchings = [2, 3, 5, 10, 15]
    runs = {
        b: {m: curves(base.with_(branching=b), m) for m in ("maxentirl", "erb", "erb+eqb")}
        for b in branchings
    }
    area = {b: {m: c.mean() for m, c in r.items()} for b, r in runs.items()}
    behind = [b for b in branchings if area[b]["erb+eqb"] < area[b]["erb"]]
    assert behind == [10, 15], behind
    for b in (10, 15):
        half = {
            m: first_at_or_above(runs[b][m].mean(0, keepdims=True), 0.5 * base.depth)[0]
            for m in ("erb", "erb+eqb")
        }
        assert half["erb+eqb"] > half["erb"], (b, half)
    for method in ("erb", "erb+eqb"):
        end = [
            runs[b][method][:, -1].mean() - runs[b]["maxentirl"][:, -1].mean() for b in branchings
        ]
        assert all(g > 0 for g in end[1:]) and np.all(np.diff(end) >= 0), (method, end)
        gain = [area[b][method] - area[b]["maxentirl"] for b in branchings]
        assert np.all(np.diff(gain[:4]) > 0) and gain[4] < gain[3], (method, gain)
    finals = {b: {m: c[:, -1].mean() for m, c in r.items()} for b, r in runs.items()}
    assert abs(finals[5]["erb"] - finals[15]["erb"]) < 0.2
    assert finals[5]["maxentirl"] - finals[15]["maxentirl"] > 1.5


PAPER_SOURCE = Path(os.environ.get("PAPER_SOURCE", ROOT.parent / "shared" / "paper"))
# A quotation the course attributes to the paper: straight after "the paper's", "says:",
# "writes", "Table N (" / "Figure N (", or "the missing".
QUOTED = re.compile(
    r"(?:paper's|paper says|says:|writes|(?:Table|Figure) \d+ \(|the missing)\s*\"([^\"]{3,600})\"",
    re.I,
)


def _words(text: str) -> str:
    """Lower-case words only: LaTeX commands, markup and punctuation dropped."""
    return re.sub(r"[^a-z0-9]+", " ", re.sub(r"\\[a-zA-Z]+", " ", text).lower()).strip()


def test_every_quotation_of_the_paper_is_word_for_word_the_paper_s():
    """Checks each sentence that quotes the paper in the notebooks, the book and the READMEs:
    the quoted words are the paper's, in its spelling (notebook 3 quotes Section 6's
    "significantly accelerates learning", not a paraphrase)."""
    files = sorted(PAPER_SOURCE.glob("*.t*")) if PAPER_SOURCE.is_dir() else []
    if not files:
        pytest.skip(f"the paper's LaTeX source is not at {PAPER_SOURCE} (set PAPER_SOURCE)")
    paper_words = _words("\n".join(f.read_text(errors="replace") for f in files))
    found = {}
    sources = sorted((ROOT / "notebooks").glob("0*.py")) + sorted((ROOT / "book").glob("*.md"))
    sources += [ROOT / "README.md", *sorted(ROOT.glob("*/README.md"))]
    for path in sources:
        text = path.read_text()
        if path.suffix == ".py":  # the markdown cells: comment lines
            text = "\n".join(line[2:] for line in text.splitlines() if line.startswith("# "))
        for quote in QUOTED.findall(re.sub(r"\s*\n\s*", " ", text)):
            found.setdefault(path.relative_to(ROOT).as_posix(), []).append(quote)
    misquoted = [(f, q) for f, qs in found.items() for q in qs if _words(q) not in paper_words]
    assert not misquoted, misquoted
    assert any("significantly accelerates learning" in q for q in found["notebooks/03_eqb.py"])
    assert "normalizing force" in found["notebooks/02_erb.py"]


# ---- 03_eqb and 06_mujoco: what EQB accelerates on Hopper ---------------------------------


def own_share(bootstrap: str, iteration: int, seed: int = 3) -> float:
    """The Hopper headline run's own deterministic return at ``iteration``, as a share of the
    shipped expert's: what the IRL run's policy did beside each transfer."""
    from mujoco_exp.transfer import shipped_expert_return

    path = ROOT / "results" / "mujoco" / "Hopper-v5-fixed" / bootstrap / f"seed{seed}"
    path = path / "metrics.csv"
    with open(path, newline="") as f:
        value = float(list(csv.DictReader(f))[iteration - 1]["det_return_mean"])
    return value / shipped_expert_return("Hopper-v5")


def fresh_shares() -> dict[tuple[str, int, int], float]:
    """Each finished transfer on a learned reward: the fresh SAC's return at its budget as a share
    of the shipped expert's, by (the IRL run's bootstrap, its seed, the snapshot's iteration)."""
    from mujoco_exp.transfer import shipped_expert_return, transfer_results

    expert = shipped_expert_return("Hopper-v5")
    return {
        (r.method.split("/")[1], r.source_seed, r.source_iteration): r.final / expert
        for r in transfer_results(ROOT / "results" / "mujoco" / "Hopper-v5-reward")
        if r.method and r.finished
    }


@functools.cache
def spearman(bootstrap: str, seed: int, iteration: int) -> dict[str, float]:
    """Spearman's correlation of a Hopper headline run's reward snapshot with the task's reward,
    over each source of the committed state set and over all of it ("all")."""
    from mujoco_exp.reward_quality import correlations, load_state_set
    from mujoco_exp.snapshots import load_snapshot

    states = load_state_set(ROOT / "results" / "mujoco" / "Hopper-v5-reward" / "states.npz")
    run = ROOT / "results" / "mujoco" / "Hopper-v5-fixed" / bootstrap / f"seed{seed}"
    reward = load_snapshot(run / "reward" / f"iter{iteration:04d}.pt")[0]
    return {k: v[1] for k, v in correlations(reward, states).items()}


def notebook_text(name: str) -> str:
    return " ".join((ROOT / "notebooks" / f"{name}.py").read_text().replace("# ", "").split())


def test_on_hopper_eqb_accelerates_the_policy_not_the_reward():
    """Notebook 3: "after 10 iterations ERB+EQB's own policy is at the expert's level on both
    seeds and MaxEntIRL's far below it (about a third on seed 3, a tenth on seed 4), yet a fresh
    SAC learns as much from either reward: about a third of the expert on seed 3, standing in
    place, and more than half on seed 4"; "After 60 iterations ERB+EQB's own policy is at the
    expert's level on seed 3 and has fallen to a third on seed 4, and a fresh SAC learns less
    from its reward than from MaxEntIRL's on both seeds". Notebook 6: the same, with ERB's
    rewards, the true-reward control past 90%, and the pooled Spearman correlations it quotes
    for iteration 10 and, on seed 3, iteration 60."""
    from mujoco_exp.transfer import shipped_expert_return, transfer_results

    fresh = fresh_shares()
    for seed in (3, 4):
        assert own_share("erb+eqb", 10, seed) >= 0.9 > 0.4 >= own_share("none", 10, seed)
        assert abs(fresh["erb+eqb", seed, 10] - fresh["none", seed, 10]) < 0.05
        assert fresh["erb+eqb", seed, 60] + 0.1 < min(
            fresh["none", seed, 60], fresh["erb", seed, 60]
        )
    assert 0.25 <= own_share("none", 10, 3) <= 0.4 and own_share("none", 10, 4) < 0.15
    assert all(0.25 <= fresh[b, 3, 10] <= 0.4 < 0.5 < fresh[b, 4, 10] for b in ("erb+eqb", "none"))
    assert own_share("erb+eqb", 60, 3) >= 0.9 and 0.25 <= own_share("erb+eqb", 60, 4) <= 0.4
    # "little more than a third against about two thirds on seed 3, about two thirds against
    # nearly nine tenths on seed 4"
    assert 0.33 <= fresh["erb+eqb", 3, 60] <= 0.45 and 0.55 <= fresh["none", 3, 60] <= 0.75
    assert 0.55 <= fresh["erb+eqb", 4, 60] <= 0.75 and 0.8 <= fresh["none", 4, 60] < 0.9

    expert = shipped_expert_return("Hopper-v5")
    study = ROOT / "results" / "mujoco" / "Hopper-v5-reward"
    control = [r for r in transfer_results(study) if not r.method]
    assert control and all(r.finished and r.final / expert > 0.9 for r in control)

    at_10 = "; ".join(
        "{:.2f}, {:.2f} and {:.2f} on seed {}".format(
            *(spearman(b, seed, 10)["all"] for b in ("erb+eqb", "none", "erb")), seed
        )
        for seed in (3, 4)
    )
    at_60 = [spearman(b, 3, 60) for b in ("erb+eqb", "none", "erb")]
    random_60 = "{:+.2f} against {:+.2f} and {:+.2f}".format(*(s["random"] for s in at_60))
    assert max(s["all"] for s in at_60) - min(s["all"] for s in at_60) < 0.05  # "about alike"
    assert at_60[0]["random"] + 0.1 < min(s["random"] for s in at_60[1:])
    at_60_seed_4 = [spearman(b, 4, 60) for b in ("erb+eqb", "none", "erb")]
    seed_4 = "({:+.2f} against {:+.2f} and {:+.2f}) and the pooled ones worst ".format(
        *(s["random"] for s in at_60_seed_4)
    ) + "({:.2f} against {:.2f} and {:.2f})".format(*(s["all"] for s in at_60_seed_4))
    assert at_60_seed_4[0]["random"] > max(s["random"] for s in at_60_seed_4[1:])
    assert at_60_seed_4[0]["all"] < min(s["all"] for s in at_60_seed_4[1:])
    for name, quote in (
        ("03_eqb", "a fresh SAC learns as much from either reward: about a third of the expert"),
        ("03_eqb", "learns less from its reward than from MaxEntIRL's on both seeds"),
        ("06_mujoco", f"(pooled Spearman {at_10}, for ERB+EQB, MaxEntIRL and ERB)"),
        ("06_mujoco", f"which ERB+EQB's ranks worst ({random_60})"),
        ("06_mujoco", f"ERB+EQB's ranks the random policy's states best {seed_4}"),
    ):
        assert " ".join(quote.split()) in notebook_text(name), (name, quote)


def test_readme_says_what_eqb_accelerates_on_hopper_with_the_committed_numbers():
    """README.md's paragraph "What ERB+EQB accelerates on Hopper" quotes, for seeds 3 and 4, the
    IRL runs' own policies and the fresh SAC's share of the expert on each reward at iterations
    10 and 60, and the true-reward control's range, all read here from the committed runs."""
    from mujoco_exp.transfer import shipped_expert_return, transfer_results

    expert = shipped_expert_return("Hopper-v5")
    study = ROOT / "results" / "mujoco" / "Hopper-v5-reward"
    control = sorted(r.final / expert for r in transfer_results(study) if not r.method)
    fresh = fresh_shares()

    def pair(bootstrap, iteration, share=lambda b, s, i: fresh[b, s, i]):
        return " and ".join(f"{share(bootstrap, s, iteration):.0%}" for s in (3, 4))

    def own(bootstrap, seed, iteration):
        return own_share(bootstrap, iteration, seed)

    text = " ".join((ROOT / "README.md").read_text().split())
    for quote in (
        f"ERB+EQB's own policy is at {pair('erb+eqb', 10, own)} of the expert (seeds 3, 4) and "
        f"MaxEntIRL's at {pair('none', 10, own)}",
        f"a fresh SAC reaches {pair('erb+eqb', 10)} on ERB+EQB's rewards and "
        f"{pair('none', 10)} on MaxEntIRL's",
        f"it reaches {pair('erb+eqb', 60)} on ERB+EQB's, {pair('none', 60)} on MaxEntIRL's and "
        f"{pair('erb', 60)} on ERB's, while ERB+EQB's own policy is at {pair('erb+eqb', 60, own)}",
        f"the same SAC reaches {control[0]:.0%}-{control[-1]:.0%}".replace("%-", "-"),
    ):
        assert quote in text, quote


def test_notebook_6_sqil_rises_as_fast_as_erb_eqb_and_does_not_come_back():
    """Checks notebook 6's SQIL cell: "SQIL ... reaches 90% of the expert at iterations 2 and 3,
    as soon as ERB+EQB (5 and 3)"; "from iteration 9 (seed 0) and 8 (seed 1) it stands at about
    1000 ... (their means over iterations 11-60: 31% and 30% against MaxEntIRL's 30% and 34%),
    and is at 90% in only 3% and 5% of its iterations from the first one at 90%. ERB+EQB on the
    same seeds is there in 46% and 55% of them, and averages 51% and 67%"; and the first
    stability study's frozen-reward run "at 90% in 33% and 33% of its iterations"."""
    import contextlib

    from mujoco_exp.report import stays_fraction
    from mujoco_exp.results import first_reach, load_groups

    mujoco = ROOT / "results" / "mujoco"
    with contextlib.chdir(ROOT):
        groups = load_groups([str(mujoco / "Hopper-v5-sqil"), str(mujoco / "Hopper-v5-fixed")])
        stability = load_groups([str(mujoco / "Hopper-v5-eqb-stability")])
    by = {g.bootstrap: g for g in groups}
    sqil = by["sqil"]
    assert sqil.seeds[:2] == [0, 1] and sqil.det.shape[1] == 60

    def seeds01(bootstrap, statistic):
        g = by[bootstrap]
        return [round(100 * statistic(g.det[g.seeds.index(s)], g.expert)) for s in (0, 1)]

    def first(c, e):
        return first_reach(c, 0.9 * e) / 100

    def stays(c, e):
        return stays_fraction(c, 0.9 * e)

    def mean_after(c, e):
        return c[10:].mean() / e

    assert seeds01("sqil", first) == [2, 3] and seeds01("erb+eqb", first) == [5, 3]
    assert seeds01("sqil", stays) == [3, 5] and seeds01("erb+eqb", stays) == [46, 55]
    assert seeds01("sqil", mean_after) == [31, 30] and seeds01("none", mean_after) == [30, 34]
    assert seeds01("erb+eqb", mean_after) == [51, 67]
    for seed, since in ((0, 9), (1, 8)):
        standing = sqil.det[seed, since - 1 :]
        assert abs(np.median(standing) - 1000) < 10  # "stands at about 1000"
    frozen = next(g for g in stability if g.method == "maxentirl/erb+eqb [frozen r]")
    assert [round(100 * stays(c, frozen.expert)) for c in frozen.det] == [33, 33]
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert "(90% at iterations 2 and 3 on seeds 0 and 1, ERB+EQB 5 and 3)" in readme
