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

from toytree.tree import TreeMDP

ENV_ID = "toytree/Tree-v0"  # registered in toytree/__init__.py


class TreeEnv(gym.Env):
    """The tree MDP of Section 6 (``TreeMDP``'s docstring has its Description, Action Space,
    Reward and Episode End sections).

    ## Observation Space
    ``Discrete(n_nodes)``: the node id in heap layout (root 0).

    ## Action Space
    ``Discrete(branching)``, or ``Discrete(branching + 1)`` with ``parent_action``.

    ## Arguments
    ``branching``, ``depth``, ``shaky``, ``parent_action``, ``horizon``, ``absorbing_leaf``:
    keyword arguments, as ``TreeMDP``'s. The
    shaky hands draw from the env's ``np_random``, seeded by ``reset(seed=...)``.
    ``info`` holds the node's ``level`` and, after a step, the ``executed_action``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, **knobs: Any) -> None:
        self.tree = TreeMDP(**knobs)  # branching, depth, shaky, parent_action, horizon
        self.observation_space = spaces.Discrete(self.tree.n_nodes)
        self.action_space = spaces.Discrete(self.tree.n_actions)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.tree._rng = self.np_random  # one generator: gymnasium's seeding rules hold
        return self.tree.reset()

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        return self.tree.step(int(np.asarray(action)))
