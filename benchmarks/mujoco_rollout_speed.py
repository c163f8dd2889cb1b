"""Rollout steps per second: the IRL learner's trajectories vs a bare ``env.step()`` loop.

Bare: random actions from ``action_space.sample()``, reset on episode end. Ours:
``fixed_horizon_states`` with the SAC actor sampling actions (numpy forward pass), as in every
IRL iteration's learner trajectories; also the same with the actor called through torch, to
show why acting goes through numpy. Steps counted are real ``env.step`` calls.

    python benchmarks/mujoco_rollout_speed.py [--env Hopper-v5] [--steps 20000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from mujoco_exp.config import SACConfig
from mujoco_exp.envs import fixed_horizon_states, make_env
from mujoco_exp.sac import SAC


class CountingEnv:
    """Counts env.step calls of the wrapped env."""

    def __init__(self, env):
        self.env, self.steps = env, 0

    def reset(self, **kw):
        return self.env.reset(**kw)

    def step(self, action):
        self.steps += 1
        return self.env.step(action)


def bare(env_id: str, steps: int) -> float:
    env = make_env(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def learner_rollouts(env_id: str, steps: int, through_torch: bool) -> float:
    env = CountingEnv(make_env(env_id))
    obs_dim, act_dim = env.env.observation_space.shape[0], env.env.action_space.shape[0]
    sac = SAC(obs_dim, act_dim, float(env.env.action_space.high[0]), SACConfig(env=env_id))
    if through_torch:
        sac.numpy_actor = None
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    k = 0
    while env.steps < steps:
        fixed_horizon_states(env, lambda o: sac.act(o, rng), k, 1000)
        k += 1
    return env.steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--steps", type=int, default=20_000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    base = bare(args.env, args.steps)
    ours = learner_rollouts(args.env, args.steps, through_torch=False)
    via_torch = learner_rollouts(args.env, args.steps, through_torch=True)
    print(f"{args.env}, {args.steps} env steps each")
    print(f"bare env.step, random actions       {base:8.0f} steps/s")
    print(
        f"learner rollouts, numpy actor       {ours:8.0f} steps/s  ratio {ours / base:.2f}x"
        "  (target >= 0.7x)"
    )
    print(
        f"learner rollouts, torch actor       {via_torch:8.0f} steps/s  ratio "
        f"{via_torch / base:.2f}x"
    )


if __name__ == "__main__":
    main()
