"""The toy tree MDP of Section 6, with the "shaky hands" variant of Section 4.1.

Nodes are integers in heap layout: the root is 0 and the children of node ``i`` are
``b*i + 1 .. b*i + b`` (action ``a`` leads to ``b*i + 1 + a``), so the parent of ``i > 0`` is
``(i - 1) // b`` and no table of edges is ever stored. The leftmost path is 0, 1, b + 1, ...
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toytree.errors import ConfigError

LEFTMOST = 0  # the expert's action and the only rewarded one


@dataclass(frozen=True)
class ExpertDemo:
    """The expert's clean demonstration of the leftmost path, one row per transition.

    ``next_action`` is a'_E, the expert's action at ``next_node`` (needed by EQB, Eq. 4); it is
    -1 where ``next_node`` is a leaf (``done`` is True there, so no target uses it).
    """

    node: np.ndarray
    action: np.ndarray
    next_node: np.ndarray
    next_action: np.ndarray
    done: np.ndarray


class TreeMDP:
    """A b-ary tree; the reward is given only for the leftmost action on the leftmost path.

    ## Description
    The agent starts at the root of a complete b-ary tree of ``depth`` action levels (the paper's
    "7 levels" are ``depth=6``: root, five inner levels, leaves) and walks down. The expert always
    takes the leftmost branch. With ``parent_action`` an extra action climbs back up, so a
    learner knocked off the path can recover (Section 4.1).

    ## Action Space
    ``Discrete(b)`` (``Discrete(b + 1)`` with ``parent_action``): action ``a < b`` goes to child
    ``a`` (0 is leftmost); action ``b`` goes to the parent, and at the root it stays at the root.

    ## Observation
    The node id, an ``int`` in ``[0, (b**(depth+1) - 1) / (b - 1))`` in heap layout.

    ## Reward
    1 for executing action 0 at the leftmost-path node of level ``k`` when the episode has not been
    deeper than level ``k`` on the leftmost path before, else 0. Without the parent action this
    is exactly "1 for each leftmost action on the leftmost path". With it, each level's reward is
    paid once per episode, so going up and down cannot farm reward: the return equals the
    deepest level reached on the leftmost path (reaching level k+1 of the path requires passing
    through level k), at most ``depth``, which is the expert's return.

    ## Episode End
    Terminated at a leaf (level ``depth``, d = 1 in the critic targets). Truncated after
    ``horizon`` steps (only reachable with the parent action: otherwise a leaf comes first).

    ## Arguments
    ``branching`` (b >= 2), ``depth`` (>= 1), ``shaky`` (probability in [0, 1) that the executed
    action is replaced by a uniformly random one, the chosen one included), ``parent_action``,
    ``horizon`` (>= depth; default ``2 * depth``).

    ``reset``/``step`` run one episode for teaching; ``step_batch`` moves many agents at once
    for experiments. The expert's demonstration (``expert_demo``) is clean: no shaky hands.
    """

    def __init__(
        self,
        branching: int = 10,
        depth: int = 6,
        shaky: float = 0.0,
        parent_action: bool = False,
        horizon: int | None = None,
        absorbing_leaf: bool = False,
    ) -> None:
        horizon = 2 * depth if horizon is None else horizon
        check_tree_knobs(branching, depth, shaky, horizon)
        if absorbing_leaf and not parent_action:
            raise ConfigError(
                "absorbing-leaf needs the parent action (without it every "
                "episode reaches a leaf after depth steps)"
            )
        self.absorbing_leaf = absorbing_leaf
        self.branching = branching
        self.depth = depth
        self.shaky = shaky
        self.parent_action = parent_action
        self.horizon = horizon
        self.n_actions = branching + int(parent_action)
        # first_node[k] is the leftmost node of level k, (b**k - 1) / (b - 1); exact integers
        self.first_node = np.array(
            [(branching**k - 1) // (branching - 1) for k in range(depth + 2)], dtype=np.int64
        )
        self.n_internal = int(self.first_node[depth])  # nodes with actions; leaves have none
        self.n_nodes = int(self.first_node[depth + 1])
        # the nodes that have table rows: with an absorbing leaf the leaves act too
        self.n_states = self.n_nodes if absorbing_leaf else self.n_internal
        self._node = 0
        self._deepest = 0
        self._t = 0
        self._rng = np.random.default_rng()

    # ---- structure -------------------------------------------------------------------------

    def level(self, nodes: np.ndarray) -> np.ndarray:
        """Level of each node (root 0, leaves ``depth``), by exact integer search."""
        return np.searchsorted(self.first_node, nodes, side="right") - 1

    def path_level(self, nodes: np.ndarray) -> np.ndarray:
        """Level of each node's deepest ancestor on the leftmost path (itself if on the path).

        A node at level l with offset o = node - first_node[l] descends from the path node of
        level k exactly when o < b**(l - k), so k = l - (number of base-b digits of o).
        """
        levels = self.level(nodes)
        offsets = np.asarray(nodes) - self.first_node[levels]
        powers = self.branching ** np.arange(self.depth + 1, dtype=np.int64)
        return levels - np.searchsorted(powers, offsets, side="right")

    def next_node(self, nodes: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Where executing ``actions`` at ``nodes`` leads (children, or the parent for action b)."""
        child = self.branching * nodes + (actions + 1)
        if not self.parent_action:
            return child
        parent = np.maximum(nodes - 1, 0) // self.branching  # the root's parent is the root
        moved = np.where(actions == self.branching, parent, child)
        if self.absorbing_leaf:  # every action at a leaf stays there
            return np.where(np.asarray(nodes) >= self.n_internal, nodes, moved)
        return moved

    def executed_action(self, chosen: np.ndarray, u_slip: np.ndarray, u_action: np.ndarray):
        """Shaky hands: with probability ``shaky`` the chosen action is replaced by a uniform one.

        ``u_slip`` and ``u_action`` are uniforms in [0, 1) of the same shape as ``chosen``.
        """
        random_action = np.minimum((u_action * self.n_actions).astype(np.int64), self.n_actions - 1)
        return np.where(u_slip < self.shaky, random_action, chosen)

    def step_batch(self, nodes: np.ndarray, actions: np.ndarray, deepest: np.ndarray):
        """Execute ``actions`` (already past the shaky hands) at ``nodes`` for many agents.

        ``deepest`` is each agent's deepest leftmost-path level so far. Returns
        ``(next_nodes, rewards, terminated, next_deepest)``: the true reward of the class
        docstring, and whether ``next_nodes`` is a leaf.
        """
        next_nodes = self.next_node(nodes, actions)
        levels = self.level(nodes)
        on_path = nodes == self.first_node[levels]
        rewarded = on_path & (np.asarray(actions) == LEFTMOST) & (levels >= deepest)
        rewarded &= levels < self.depth  # an absorbing leaf pays no true reward
        next_deepest = np.where(rewarded, levels + 1, deepest)
        terminated = next_nodes >= self.n_internal
        if self.absorbing_leaf:  # the episode runs on to the horizon
            terminated = np.zeros_like(terminated)
        return next_nodes, rewarded.astype(np.float64), terminated, next_deepest

    def expert_demo(self) -> ExpertDemo:
        """The expert's clean walk down the leftmost path (``depth`` transitions); with an
        absorbing leaf it then stays at the leaf (action 0) until the horizon."""
        leaf = self.first_node[self.depth]
        stay = self.horizon - self.depth if self.absorbing_leaf else 0
        nodes = np.concatenate([self.first_node[: self.depth], np.full(stay, leaf)])
        n = len(nodes)
        next_action = np.zeros(n, dtype=np.int64)
        done = np.zeros(n, dtype=bool)
        if not self.absorbing_leaf:
            next_action[-1] = -1
            done[-1] = True
        return ExpertDemo(
            node=nodes,
            action=np.zeros(n, dtype=np.int64),
            next_node=np.concatenate([self.first_node[1 : self.depth + 1], np.full(stay, leaf)]),
            next_action=next_action,
            done=done,
        )

    # ---- Gymnasium-style single episode, for teaching ----------------------------------------

    def reset(self, seed: int | None = None) -> tuple[int, dict]:
        """Start an episode at the root. Returns ``(observation, info)`` as Gymnasium does."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._node, self._deepest, self._t = 0, 0, 0
        return 0, {"level": 0}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        """Take ``action``; returns ``(observation, reward, terminated, truncated, info)``.

        ``info["executed_action"]`` is what the shaky hands actually did.
        """
        if not 0 <= action < self.n_actions:
            raise ValueError(f"action must be in [0, {self.n_actions}), got {action}")
        over = self._node >= self.n_internal and not self.absorbing_leaf
        if over or self._t >= self.horizon:
            raise RuntimeError("the episode is over: call reset()")
        executed = int(self.executed_action(np.array(action), *self._rng.random(2)))
        node, reward, terminated, deepest = self.step_batch(
            np.array([self._node]), np.array([executed]), np.array([self._deepest])
        )
        self._node, self._deepest, self._t = int(node[0]), int(deepest[0]), self._t + 1
        truncated = not terminated[0] and self._t >= self.horizon
        info = {"level": int(self.level(node)[0]), "executed_action": executed}
        return self._node, float(reward[0]), bool(terminated[0]), truncated, info


def check_tree_knobs(branching: int, depth: int, shaky: float, horizon: int) -> None:
    """Raise ``ConfigError`` (a ``ValueError``) with a one-line message for a tree that cannot
    be built."""
    if int(branching) != branching or branching < 2:
        raise ConfigError(f"branching must be an integer >= 2, got {branching}")
    if int(depth) != depth or depth < 1:
        raise ConfigError(f"depth must be an integer >= 1, got {depth}")
    if not 0.0 <= shaky < 1.0:
        raise ConfigError(f"shaky must be in [0, 1), got {shaky}")
    if int(horizon) != horizon or horizon < depth:
        raise ConfigError(f"horizon must be an integer >= depth ({depth}), got {horizon}")
    if branching ** (depth + 1) >= 2**62:
        raise ConfigError(f"a tree with branching {branching} and depth {depth} is too large")
