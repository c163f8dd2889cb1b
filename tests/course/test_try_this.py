"""The "Try this" cells of notebooks 1-7: every item has a hint and a worked solution; and the
numbers the toy notebooks' (1-5) solutions quote are the package's.

The toy solutions quote measured numbers; the tests below recompute the cheaper ones (the
curves are deterministic for their seeds) and check that the solution text prints them as
computed. Notebooks 6 and 7 quote committed results: test_try_this_mujoco.py checks those.
"""

from __future__ import annotations

import ast
import re

import numpy as np
import pytest

from coursekit import NOTEBOOKS
from coursekit.student import HINT_OPEN as HINT
from coursekit.student import SOLUTION_OPEN as SOLUTION
from tests.helpers.course_build import ROOT
from tests.helpers.try_this import assert_quoted, try_this_items
from toytree import ToyConfig, TreeMDP, course_curves, meta_policy, recipes, train
from toytree.claims import plateau
from toytree.levels import first_at_or_above
from toytree.reference import soft_value_iteration


def listed(values) -> str:
    """0.88, 0.86, 0.79: how the solutions list a row of numbers."""
    return ", ".join(f"{v:.2f}" for v in values)


def spread(values: np.ndarray) -> str:
    """153-157: the range over seeds of an iteration count."""
    return f"{int(np.min(values))}-{int(np.max(values))}"


def pm(values: np.ndarray) -> str:
    return f"{np.mean(values):.2f} ± {np.std(values):.2f}"


def curves(config: ToyConfig, method: str) -> np.ndarray:
    return course_curves.curves(config, method, 5)


def final(config: ToyConfig, method: str) -> float:
    return float(curves(config, method)[:, -1].mean())


def last_snapshot(config: ToyConfig, method: str):
    return train(config, method, seed=0, snapshot_iterations=(config.iterations,)).snapshots[
        config.iterations
    ]


def soft_greedy_left(snapshot, nodes) -> np.ndarray:
    q = snapshot.values("q", nodes)
    return np.exp(q[:, 0]) / np.exp(q).sum(axis=1)


def left_gap(snapshot, nodes) -> np.ndarray:
    q = snapshot.values("q", nodes)
    return q[:, 0] - q[:, 1:].max(axis=1)


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_every_try_this_item_has_one_hint_and_one_solution(name):
    items = try_this_items(name)
    assert list(items) == list(range(1, len(items) + 1)) and len(items) >= 3, name
    for number, text in items.items():
        assert text.count(HINT) == 1 and text.count(SOLUTION) == 1, (name, number)
        assert text.count("<details>") == text.count("</details>") == 2, (name, number)
        hint, answer = text.index(HINT), text.index(SOLUTION)
        assert hint < text.index("</details>", hint) < answer, (name, number)
        for code in re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL):
            ast.parse("\n".join(line.removeprefix("   ") for line in code.splitlines()))


def test_notebook_1_solutions():
    nb = "01_irl_on_a_tree"
    for b, at_half, at_90 in [(3, "153-157", "432-447"), (5, "251-265", "448-461")]:
        runs = curves(ToyConfig(branching=b, depth=4, iterations=600), "maxentirl")
        assert (spread(first_at_or_above(runs, 2.0)), spread(first_at_or_above(runs, 3.6))) == (
            at_half,
            at_90,
        )
        assert_quoted(nb, 1, at_half, at_90)

    small = TreeMDP(branching=3, depth=4)
    path = small.first_node[: small.depth]
    for eta in (1e-3, 1e-4):
        config = ToyConfig(branching=3, depth=4, iterations=200, policy_lr=eta)
        result = train(config, "maxentirl", seed=0, snapshot_iterations=(200,))
        snapshot = result.snapshots[200]
        assert_quoted(
            nb,
            2,
            f"{result.returns[-1]:.2f}",
            listed(snapshot.policy(path)[:, 0]),
            listed(soft_greedy_left(snapshot, path)),
        )
        if eta == 1e-3:
            reward = snapshot.values("reward", np.arange(small.n_internal))
            exact = soft_value_iteration(small, reward=reward)
            assert_quoted(
                nb,
                4,
                listed(exact.policy[path, 0]),
                listed(snapshot.policy(path)[:, 0]),
                listed(soft_greedy_left(snapshot, path)),
            )

    config = ToyConfig(branching=3, depth=4, iterations=200)
    snaps = {
        m: train(config, m, seed=0, snapshot_iterations=(5, 20, 40)).snapshots
        for m in ("maxentirl", "erb")
    }
    assert_quoted(
        nb,
        3,
        listed(snaps["erb"][5].policy(path)[:3, 0]),
        listed(snaps["erb"][20].policy(path)[:3, 0]),
        listed(snaps["maxentirl"][5].policy(path)[:3, 0]),
        listed(snaps["maxentirl"][20].policy(path)[:3, 0]),
        listed([snaps["erb"][i].policy(path)[3, 0] for i in (5, 20, 40)]),
    )


def test_notebook_2_solutions():
    nb = "02_erb"
    shaky = ToyConfig(shaky=0.2, parent_action=True, iterations=300)
    for f, at_half in [(0.25, "136-138"), (0.5, "93-96"), (1.0, "62-65")]:
        runs = curves(shaky.with_(expert_fraction=f), "erb")
        assert spread(first_at_or_above(runs, 3.0)) == at_half
        assert_quoted(nb, 1, at_half, pm(plateau(runs)))

    root = TreeMDP().first_node[:1]
    slow = ToyConfig(iterations=300, policy_lr=1e-4)
    base = ToyConfig(iterations=300)
    quoted = [f"{final(c, m):.2f}" for c in (base, slow) for m in ("maxentirl", "erb")]
    for config, method in [(base, "erb"), (slow, "erb"), (slow, "erb+eqb")]:
        snapshot = last_snapshot(config, method)
        quoted += [f"{left_gap(snapshot, root)[0]:.2f}", f"{snapshot.policy(root)[0, 0]:.2f}"]
    assert_quoted(nb, 2, *quoted, f"{final(slow, 'erb+eqb'):.2f}")

    path = TreeMDP().first_node[:6]
    actor_on_learner_rows = base.with_(policy_on_expert_states=False)
    snapshot = last_snapshot(actor_on_learner_rows, "erb")
    assert_quoted(
        nb,
        3,
        pm(curves(actor_on_learner_rows, "erb")[:, -1]),
        pm(curves(base, "maxentirl")[:, -1]),
        pm(curves(base, "erb")[:, -1]),
        pm(curves(actor_on_learner_rows, "erb+eqb")[:, -1]),
        listed(left_gap(snapshot, path)),
        f"{snapshot.policy(path)[0, 0]:.2f} and {snapshot.policy(path)[1, 0]:.2f}",
    )


def study_auc(branching: int, variant: str) -> str:
    """One area of results/toytree/eqb_study.txt at eta_pi = 1e-4, as the file prints it."""
    text = (ROOT / "results" / "toytree" / "eqb_study.txt").read_text()
    block = text.split(f"b = {branching}, eta_pi = 0.0001\n")[1].split("\n\n")[0]
    found = re.findall(rf"^\s*{re.escape(variant)}\s+([\d.]+) \+-", block, flags=re.MULTILINE)
    assert len(found) == 1, (branching, variant)
    return found[0]


def test_notebook_3_solutions():
    nb = "03_eqb"
    for b in (10, 15):
        config = ToyConfig(branching=b, policy_lr=1e-4, iterations=300)
        erb, eqb = final(config, "erb"), final(config, "erb+eqb")
        assert_quoted(
            nb, 1, f"{erb:.2f}", f"{eqb:.2f}", f"{eqb - erb:+.2f}", f"{eqb / erb:.1f} times"
        )
        assert_quoted(
            nb,
            1,
            study_auc(b, "ERB + EQB (the paper's soft-max)"),
            study_auc(b, "ERB"),
        )
    assert_quoted(nb, 2, study_auc(10, "EQB with the entropy terms (Eq. 22)"))

    slow = ToyConfig(policy_lr=1e-4, iterations=300)
    assert_quoted(
        nb,
        2,
        pm(curves(slow.with_(eqb_value="entropy-kept"), "erb+eqb")[:, -1]),
        pm(curves(slow, "erb+eqb")[:, -1]),
    )
    quoted = []
    for alpha_e in (0.1, 1.0, 10.0):
        quoted.append(f"{float(recipes.eqb_value(2.0, 1.0, alpha_e)):.4f}")
        quoted.append(f"{final(slow.with_(alpha_expert=alpha_e), 'erb+eqb'):.2f}")
    assert_quoted(nb, 3, *quoted, f"{1.5 + 10 * np.log(2):.4f}")

    w_grid, v_grid = meta_policy.brute_force_meta_value(1.0, -5.0, 1.0)
    w = float(recipes.eqb_mixing_weight(-5.0, 1.0, 1.0))
    v = float(recipes.eqb_value(-5.0, 1.0, 1.0))
    assert f"{w:.5f}" == f"{w_grid:.5f}" and f"{v:.6f}" == f"{v_grid:.6f}"
    assert_quoted(nb, 4, f"{w:.5f}", f"{v:.6f}", f"{np.log1p(np.exp(-6.0)):.4f}")


def test_notebook_4_solutions():
    nb = "04_shaky_hands"
    methods = ["bc", "maxentirl", "erb", "erb+eqb"]
    base = ToyConfig(
        shaky=0.2, parent_action=True, policy_lr=1e-2, iterations=300, eval_episodes=100
    )

    no_way_back = base.with_(parent_action=False)
    erb_left = last_snapshot(no_way_back, "erb").policy(TreeMDP().first_node[:6])[:, 0]
    assert_quoted(
        nb,
        1,
        *(pm(plateau(curves(no_way_back, m))) for m in methods),
        f"= {sum(0.82**k for k in range(1, 7)):.2f}",
        f"{erb_left[4]:.2f} and {erb_left[5]:.2f}",
    )

    mean = {m: curves(base, m).mean(axis=0) for m in methods}
    quoted = []
    for m in ("bc", "erb+eqb", "erb"):
        first = first_at_or_above(curves(base, m)[:, :51], 3.0)
        quoted.append(f"{first.mean():.0f} ± {first.std():.0f}")
    for m in ("erb+eqb", "erb"):
        ahead = mean[m] > mean["bc"]
        assert ahead[ahead.argmax() :].all()  # "neither falls behind BC again"
        quoted.append(f"iteration {ahead.argmax()}")
    assert_quoted(nb, 2, *quoted)

    quoted = [pm(plateau(curves(base, m))) for m in ("erb", "erb+eqb")]
    for eta, iterations in [(1e-1, 300), (1e-2, 300), (1e-3, 300), (1e-3, 1000)]:
        quoted.append(pm(plateau(curves(base.with_(policy_lr=eta, iterations=iterations), "bc"))))
    assert_quoted(nb, 3, *quoted)

    ends = base.with_(parent_return="final")
    assert_quoted(
        nb,
        4,
        *(
            f"{plateau(curves(base, m)).mean():.2f} {word} {plateau(curves(ends, m)).mean():.2f}"
            for m, word in [("maxentirl", "to"), ("bc", "and"), ("erb", "and")]
        ),
    )


def test_notebook_5_solutions():
    nb = "05_branching"
    slow = ToyConfig(policy_lr=1e-4, iterations=300)
    for b in (10, 15):
        config = slow.with_(branching=b)
        erb, eqb = final(config, "erb"), final(config, "erb+eqb")
        assert_quoted(nb, 1, f"{final(config, 'maxentirl'):.2f}", f"{erb:.2f}", f"{eqb - erb:+.2f}")

    shares, erb_shares, root = [], [], {}
    for b, depth in [(10, 6), (10, 7), (10, 8), (15, 6)]:
        config = ToyConfig(branching=b, depth=depth, iterations=300)
        shares.append(f"{final(config, 'maxentirl') / depth:.0%}")
        erb_shares.append(f"{final(config, 'erb') / depth:.0%}")
        path = TreeMDP(branching=b, depth=depth).first_node[:depth]
        root[b, depth] = last_snapshot(config, "maxentirl").policy(path)[:2, 0]
    assert_quoted(
        nb,
        2,
        *shares,
        ", ".join(erb_shares[:3]) + " and " + erb_shares[3],
        f"{root[10, 6][0]:.2f}, {root[10, 7][0]:.2f} and {root[10, 8][0]:.2f}",
        f"{root[15, 6][0]:.2f} at the root and {root[15, 6][1]:.2f} at level 1",
        f"{root[10, 6][0]:.2f} and {root[10, 6][1]:.2f}",
    )

    assert recipes.erb_split(100, 0.5) == (50, 50)
    erb = [f"{final(ToyConfig(branching=b, iterations=300), 'erb'):.2f}" for b in (5, 10, 15)]
    maxent = [f"{final(ToyConfig(branching=b, iterations=300), 'maxentirl'):.2f}" for b in (5, 15)]
    assert_quoted(
        nb,
        3,
        ", ".join(str(n) for n in TreeMDP(branching=5, depth=6).expert_demo().node),
        ", ".join(str(n) for n in TreeMDP(branching=15, depth=6).expert_demo().node),
        f"{erb[0]}, {erb[1]} and {erb[2]}",
        f"falls from {maxent[0]} at b = 5",
        f"{maxent[1]} at b = 15",
    )
