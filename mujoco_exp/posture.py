"""How much of an episode a planar walker's policy spends on its back.

SAC on HalfCheetah can settle in a known local optimum: the cheetah flips onto its back and
runs that way, for returns of about 2000 that more training does not lift. In the planar
walkers (HalfCheetah, Hopper, Walker2d) ``qpos[2]`` is the torso's pitch (rooty, radians, 0
upright at reset); the torso is on its back when ``|pitch| > pi / 2``. Hopper and Walker2d end
their episodes long before that, so in practice this is a HalfCheetah check.

    python -m mujoco_exp posture experts/HalfCheetah-v5/train/actor_best.pt [--episodes 3]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from mujoco_exp.envs import STREAM_EVAL_DET, episode_seed, make_env, run_episode
from mujoco_exp.expert import load_actor_file
from toytree.errors import UserError

PLANAR_WALKERS = ("HalfCheetah-v5", "Hopper-v5", "Walker2d-v5")
PITCH = 2  # qpos = (rootx, rootz, rooty, joint angles...)


@dataclass
class Posture:
    """One deterministic episode: its return, the fraction of steps on its back, and the mean
    forward velocity (m/s)."""

    episode_return: float
    on_back: float
    x_velocity: float

    def __str__(self) -> str:
        return (
            f"return {self.episode_return:.0f}, on its back {self.on_back:.0%} of steps, "
            f"mean x velocity {self.x_velocity:.2f}"
        )


def fraction_on_back(pitches: np.ndarray) -> float:
    """Fraction of pitch angles (radians) with the torso past vertical: |pitch| > pi / 2."""
    return float(np.mean(np.abs(pitches) > np.pi / 2))


def episode_posture(env: gym.Env, policy: Callable[[np.ndarray], np.ndarray], seed: int) -> Posture:
    """``Posture`` of one episode of ``policy`` (obs -> action) in a planar walker's ``env``."""
    pitches, speeds = [], []

    def record(env: gym.Env, info: dict) -> None:
        pitches.append(env.unwrapped.data.qpos[PITCH])
        speeds.append(info["x_velocity"])

    total, _ = run_episode(env, policy, seed, record)
    return Posture(total, fraction_on_back(np.array(pitches)), float(np.mean(speeds)))


def posture(
    env_id: str, policy: Callable[[np.ndarray], np.ndarray], episodes: int
) -> list[Posture]:
    """``Posture`` of ``episodes`` episodes of ``policy`` (obs -> action), from the start states
    of the deterministic evaluations."""
    if env_id not in PLANAR_WALKERS:
        raise UserError(f"posture is defined for {', '.join(PLANAR_WALKERS)}, not {env_id}")
    env = make_env(env_id)
    return [
        episode_posture(env, policy, episode_seed(0, STREAM_EVAL_DET, episode))
        for episode in range(episodes)
    ]


def actor_posture(path: str, episodes: int) -> list[Posture]:
    """``posture`` of the deterministic actor in an ``actor.pt`` written by ``train-expert``."""
    saved, actor = load_actor_file(path)
    return posture(saved["env"], lambda obs: actor(obs, None), episodes)
