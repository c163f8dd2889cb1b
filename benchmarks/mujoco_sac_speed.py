"""SAC gradient updates per second: mujoco_exp vs Stable-Baselines3, side by side in one run.

Same sizes (Hopper-v5 dims 11/3, 256x256 actor and twin critics), batch 100, fixed alpha 0.2,
one torch thread, replay filled with the same random transitions; each timed over the same
number of updates (batch sampling included). Also prints where our update's time goes.

    python benchmarks/mujoco_sac_speed.py [--updates 2000] [--batch 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from mujoco_exp.config import SACConfig
from mujoco_exp.sac_agent import Learner


def ours(updates: int, batch: int, fill: np.ndarray) -> float:
    learner = Learner(SACConfig(env="Hopper-v5", batch_size=batch, replay_size=len(fill[0])))
    obs, act, rew, nxt = fill
    for i in range(len(obs)):
        learner.buffer.store(obs[i], act[i], rew[i], nxt[i], False)
    for _ in range(20):  # warm-up
        learner.sac.update(learner.uniform_batch())
    start = time.perf_counter()
    for _ in range(updates):
        learner.sac.update(learner.uniform_batch())
    return updates / (time.perf_counter() - start)


def stable_baselines(updates: int, batch: int, fill: np.ndarray) -> float:
    import gymnasium as gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.logger import configure

    env = gym.make("Hopper-v5")
    model = SAC(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=len(fill[0]),
        batch_size=batch,
        tau=0.005,
        gamma=0.99,
        ent_coef=0.2,
        learning_starts=0,
        policy_kwargs={"net_arch": [256, 256]},
        device="cpu",
        seed=0,
        verbose=0,
    )
    model.set_logger(configure(None, []))
    obs, act, rew, nxt = fill
    for i in range(len(obs)):
        model.replay_buffer.add(
            obs[i : i + 1], nxt[i : i + 1], act[i : i + 1], rew[i : i + 1], np.zeros(1), [{}]
        )
    model.train(gradient_steps=20, batch_size=batch)  # warm-up
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=batch)
    return updates / (time.perf_counter() - start)


def profile(updates: int, batch: int) -> None:
    """Share of the update spent in each phase (torch profiler, CPU time by operator)."""
    learner = Learner(SACConfig(env="Hopper-v5", batch_size=batch, replay_size=10_000))
    rng = np.random.default_rng(0)
    for _ in range(5000):
        learner.buffer.store(
            rng.normal(size=11), rng.uniform(-1, 1, 3), 1.0, rng.normal(size=11), False
        )
    for _ in range(20):
        learner.sac.update(learner.uniform_batch())
    with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as prof:
        for _ in range(updates):
            learner.sac.update(learner.uniform_batch())
    print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=12))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--updates", type=int, default=2000)
    parser.add_argument("--batch", type=int, default=100)
    parser.add_argument("--profile", action="store_true", help="also print a torch profile")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    n = 20_000
    fill = (
        rng.normal(size=(n, 11)).astype(np.float32),
        rng.uniform(-1, 1, (n, 3)).astype(np.float32),
        rng.normal(size=n).astype(np.float32),
        rng.normal(size=(n, 11)).astype(np.float32),
    )
    ups_ours = ours(args.updates, args.batch, fill)
    ups_sb3 = stable_baselines(args.updates, args.batch, fill)
    print(f"batch {args.batch}, 256x256, 1 torch thread, {args.updates} updates each")
    print(f"mujoco_exp SAC        {ups_ours:8.1f} updates/s")
    print(f"Stable-Baselines3 SAC {ups_sb3:8.1f} updates/s")
    print(f"ratio                 {ups_ours / ups_sb3:8.2f}x  (target >= 1.5x)")
    if args.profile:
        profile(min(args.updates, 500), args.batch)


if __name__ == "__main__":
    main()
