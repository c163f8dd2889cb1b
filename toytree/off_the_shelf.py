"""An off-the-shelf deep RL agent on the tree, with the true reward and no expert.

The baseline the paper's recipes are measured against is an IRL learner that must find the
expert's states by exploring. This module asks how hard that exploration is in the first place:
Stable-Baselines3's DQN, with its default settings, learns the tree from the true reward alone,
for as many environment steps as the toy's IRL learner takes (``learner_env_steps``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toytree.config import ToyConfig


@dataclass(frozen=True)
class AgentCurve:
    """Greedy (deterministic) return of the agent after each of ``steps`` environment steps."""

    steps: np.ndarray
    returns: np.ndarray


def learner_env_steps(config: ToyConfig) -> int:
    """Environment steps the toy's learner takes in a run of ``config``: ``rollouts`` episodes
    per iteration, each ``depth`` steps long on the plain tree (no parent action, no shaky
    hands: an episode ends at its leaf)."""
    if config.parent_action or config.shaky > 0:
        raise ValueError("learner_env_steps counts episodes of the plain tree only")
    return config.iterations * config.rollouts * config.depth


def greedy_return(model, env) -> float:
    """The return of one episode with the agent's greedy actions (the plain tree is
    deterministic, so one episode is the policy's return)."""
    obs, _ = env.reset(seed=0)
    total, done = 0.0, False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, _ = env.step(action)
        total, done = total + float(reward), terminated or truncated
    return total


def dqn_true_reward_curve(
    config: ToyConfig, steps: int, seed: int, evaluations: int = 10
) -> AgentCurve:
    """Stable-Baselines3's DQN with its default settings on the plain tree of ``config``
    (branching, depth), learning from the true reward for ``steps`` environment steps, its
    greedy return measured ``evaluations`` times along the way. The tree is observed as the
    path of actions from the root (``TreeEnv(observation="path")``): the paper's tree has a
    million nodes, too many to one-hot encode, and only 6 x 11 path entries."""
    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback

    from toytree.gym_env import TreeEnv

    torch.set_num_threads(1)
    knobs = dict(observation="path", branching=config.branching, depth=config.depth)
    model = DQN("MlpPolicy", TreeEnv(**knobs), seed=seed, device="cpu", verbose=0)
    evaluation_env = TreeEnv(**knobs)
    marks = np.linspace(0, steps, evaluations + 1).astype(int)[1:]
    returns: list[float] = []

    class Evaluate(BaseCallback):  # one learn() call: DQN's exploration schedule is its own
        def _on_step(self) -> bool:
            if self.num_timesteps in marks:
                returns.append(greedy_return(self.model, evaluation_env))
            return True

    model.learn(steps, callback=Evaluate())
    return AgentCurve(marks, np.array(returns))
