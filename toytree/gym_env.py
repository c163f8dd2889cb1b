"""The tree MDP as a registered gymnasium env: ``gymnasium.make("toytree/Tree-v0", ...)``.

A thin ``gymnasium.Env`` over ``TreeMDP`` (which stays dependency-free and keeps its batched
fast paths), so off-the-shelf agents (Stable-Baselines3's DQN or PPO, say) run on the tree.
Registered by ``import toytree`` when gymnasium is installed (``toytree/__init__.py``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import InvalidAction, ResetNeeded

from toytree.tree import TreeMDP

ENV_ID = "toytree/Tree-v0"  # registered in toytree/__init__.py
OBSERVATIONS = ("node", "path")


class TreeEnv(gym.Env):
    """The tree MDP of Section 6 (``TreeMDP``'s docstring has its Description, Action Space,
    Reward and Episode End sections).

    ## Observation Space
    ``observation="node"`` (default): ``Discrete(n_nodes)``, the node id in heap layout (root
    0). ``observation="path"``: ``MultiDiscrete([b + 1] * depth)``, the actions that lead from
    the root to the node, level by level, with ``b`` for the levels below it. The two name the
    same node; the path is the compact one for a network (an agent one-hot encodes either, and
    the paper's tree has a million nodes but only 6 x 11 path entries).

    ## Action Space
    ``Discrete(branching)``, or ``Discrete(branching + 1)`` with ``parent_action``.

    ## Arguments
    ``observation`` ("node" or "path"), then ``branching``, ``depth``, ``shaky``,
    ``parent_action``, ``horizon``, ``absorbing_leaf``: keyword arguments, as ``TreeMDP``'s. The
    shaky hands draw from the env's ``np_random``, seeded by ``reset(seed=...)``.
    ``info`` holds the node's ``level`` and, after a step, the ``executed_action``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, observation: str = "node", **knobs: Any) -> None:
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        self.tree = TreeMDP(**knobs)  # branching, depth, shaky, parent_action, horizon
        self.observation = observation
        b, depth = self.tree.branching, self.tree.depth
        if observation == "node":
            self.observation_space = spaces.Discrete(self.tree.n_nodes)
        else:
            self.observation_space = spaces.MultiDiscrete([b + 1] * depth)
        self.action_space = spaces.Discrete(self.tree.n_actions)
        self._reset_done = False

    def observe(self, node: int) -> Any:
        """The observation of ``node``: its id, or the path of actions that leads to it."""
        if self.observation == "node":
            return node
        b = self.tree.branching
        path = np.full(self.tree.depth, b, dtype=np.int64)
        level = int(self.tree.level(np.array([node]))[0])
        for k in range(level - 1, -1, -1):  # child of p by action a is b p + 1 + a
            node, path[k] = divmod(node - 1, b)
        return path

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.tree._rng = self.np_random  # one generator: gymnasium's seeding rules hold
        node, info = self.tree.reset()
        self._reset_done = True
        return self.observe(node), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One step; refuses, as gymnasium's own envs do, a step before ``reset``
        (``gymnasium.error.ResetNeeded``) and an action outside ``action_space``
        (``gymnasium.error.InvalidAction``: 1.7 or True is no action, where ``int`` would
        quietly make them 1)."""
        if not self._reset_done:
            raise ResetNeeded("call reset() before step()")
        if isinstance(action, bool | np.bool_) or not self.action_space.contains(action):
            raise InvalidAction(f"action {action!r} is not in {self.action_space}")
        node, reward, terminated, truncated, info = self.tree.step(int(action))
        return self.observe(node), reward, terminated, truncated, info
