"""Soft value iteration: the exact soft-optimal values of a tree for a given reward table.

It is the reference the learner is checked against: with the reward held fixed, SAC's
policy evaluation and improvement (Eq. 11-15) converge to these Q values and this policy,
pi*(a|s) = exp((Q*(s, a) - V*(s)) / alpha) (Section 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toytree.tree import LEFTMOST, TreeMDP


@dataclass(frozen=True)
class SoftSolution:
    """Dense arrays over the inner nodes (heap ids 0 .. n_internal - 1)."""

    q: np.ndarray  # (n_internal, n_actions)
    v: np.ndarray  # (n_internal,)
    policy: np.ndarray  # (n_internal, n_actions)


def path_reward(mdp: TreeMDP) -> np.ndarray:
    """The true reward as a dense table: 1 for the leftmost action on the leftmost path.

    With the parent action the true reward is paid once per level (see ``TreeMDP``), which a
    table over (node, action) cannot express; this table is its per-visit version.
    """
    reward = np.zeros((mdp.n_internal, mdp.n_actions))
    reward[mdp.first_node[: mdp.depth], LEFTMOST] = 1.0
    return reward


def soft_value_iteration(
    mdp: TreeMDP, reward: np.ndarray | None = None, alpha: float = 1.0, gamma: float = 1.0
) -> SoftSolution:
    """Soft Bellman backups over ``mdp.horizon`` steps, from the last step to the first:

        Q(s, a) = r(s, a) + gamma (1 - d) V(s'),   V(s) = alpha log sum_a exp(Q(s, a) / alpha),

    with V = 0 at leaves and after the horizon. Without the parent action every episode reaches
    a leaf within ``depth`` steps, so these are the stationary soft-optimal values; with it they
    are the values at the start of an episode (the whole horizon ahead). ``reward`` is a dense
    (n_internal, n_actions) table, the true ``path_reward`` by default. Memory is dense: about
    100 MB per table for b = 15, depth 6.
    """
    reward = path_reward(mdp) if reward is None else np.asarray(reward, dtype=np.float64)
    if reward.shape != (mdp.n_internal, mdp.n_actions):
        raise ValueError(f"reward must have shape {(mdp.n_internal, mdp.n_actions)}")
    nodes = np.arange(mdp.n_internal, dtype=np.int64)[:, None]
    next_nodes = mdp.next_node(nodes, np.arange(mdp.n_actions)[None, :])
    inner = next_nodes < mdp.n_internal
    next_inner = np.where(inner, next_nodes, 0)
    v = np.zeros(mdp.n_internal)
    steps = mdp.depth if not mdp.parent_action else mdp.horizon
    for _ in range(steps):
        q = reward + gamma * np.where(inner, v[next_inner], 0.0)
        v = alpha * np.logaddexp.reduce(q / alpha, axis=1)
    policy = np.exp((q - v[:, None]) / alpha)
    return SoftSolution(q, v, policy)
