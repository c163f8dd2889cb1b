"""Why the IRL learners of the shaky-hands toy barely beat BC when a leaf ends the episode
(``ToyConfig(absorbing_leaf=False)``; the default absorbing leaf removes the effect): a
measurement.

Prints, for ERB, ERB+EQB and MaxEntIRL (seed 0, ToyConfig's shaky-hands settings), and for BC:
1. does the learned reward pay for wandering? The learned return of the expert's path against
   the best plan under the learned reward within the horizon (hard maximum, no entropy);
2. do the learners climb back after a slip? pi(parent | off-path child of the path);
3. do they finish? pi(leftmost | path node), and at the last path node the soft-optimal
   Q values under the learned reward at alpha = 1 and in the hard limit alpha -> 0.

Usage: python diagnostics/shaky_hands.py > results/toytree/shaky_hands_diagnosis.txt
(about 30 s on one core).
"""

from __future__ import annotations

import numpy as np

from toytree import ToyConfig, soft_value_iteration, train
from toytree.learner import make_tree


def best_plan(mdp, reward: np.ndarray, gamma: float) -> tuple[float, list[str]]:
    """The best return under ``reward`` within the horizon from the root, and its actions."""
    nodes = np.arange(mdp.n_internal)[:, None]
    nxt = mdp.next_node(nodes, np.arange(mdp.n_actions)[None, :])
    inner = nxt < mdp.n_internal
    nxt_inner = np.where(inner, nxt, 0)
    values = [np.zeros(mdp.n_internal)]
    for _ in range(mdp.horizon):
        values.append((reward + gamma * np.where(inner, values[-1][nxt_inner], 0.0)).max(1))
    node, plan = 0, []
    for t in range(mdp.horizon):
        q = reward[node] + gamma * np.where(inner[node], values[-t - 2][nxt_inner[node]], 0.0)
        action = int(q.argmax())
        plan.append("left" if action == 0 else "up" if action == mdp.branching else f"a{action}")
        node = int(nxt[node, action])
        if node >= mdp.n_internal:
            break
    return float(values[-1][0]), plan


def main() -> None:
    base = ToyConfig()
    config = base.with_(
        shaky=base.shaky_probability,
        parent_action=True,
        policy_lr=base.shaky_policy_lr,
        absorbing_leaf=False,
    )
    mdp = make_tree(config)
    b, gamma = mdp.branching, config.resolved_gamma
    path = mdp.first_node[: mdp.depth]
    children = np.array([b * p + 1 + a for p in path[:-1] for a in range(1, b)])
    last = path[-1]
    print(
        f"terminal leaf, shaky {config.shaky}, parent action, horizon {mdp.horizon}, "
        f"gamma {gamma:.4f}, eta_pi {config.policy_lr:g}, {config.iterations} iterations, seed 0"
    )
    for method in ("erb", "erb+eqb", "maxentirl", "bc"):
        result = train(config, method, 0, snapshot_iterations=(300, config.iterations))
        print(
            f"\n{method}: true return {result.returns[300]:.2f} at iteration 300, "
            f"{result.returns[-1]:.2f} at {config.iterations}"
        )
        for it in (300, config.iterations):
            snap = result.snapshots[it]
            climb = snap.policy(children)[:, b].mean()
            print(
                f"  iteration {it}: pi(up | off-path child) {climb:.2f} "
                f"(uniform {1 / mdp.n_actions:.2f}); pi(left | path node) "
                + " ".join(f"{p:.2f}" for p in snap.policy(path)[:, 0])
            )
        if method == "bc":
            continue
        snap = result.snapshots[config.iterations]
        reward = snap.values("reward", np.arange(mdp.n_internal))
        expert = sum(gamma**k * reward[path[k], 0] for k in range(mdp.depth))
        plan_value, plan = best_plan(mdp, reward, gamma)
        print(
            f"  learned return of the expert's path {expert:.2f}; best plan {plan_value:.2f}: "
            + " ".join(plan)
        )
        for alpha in (1.0, 1e-3):
            sol = soft_value_iteration(mdp, reward=reward, alpha=alpha, gamma=gamma)
            print(
                f"  soft optimum at alpha {alpha:g}, last path node: Q(left, into the leaf) "
                f"{sol.q[last, 0]:.2f}, Q(up) {sol.q[last, b]:.2f}, "
                f"pi(left) {sol.policy[last, 0]:.2f}"
            )


if __name__ == "__main__":
    main()
