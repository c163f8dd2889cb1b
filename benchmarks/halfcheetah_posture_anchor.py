"""Anchor for the HalfCheetah expert: does Stable-Baselines3's SAC flip onto its back too?

Trains SB3's SAC (pinned 2.7.1) on HalfCheetah-v5 with ``train-expert``'s settings (read from
``mujoco_exp.config.ExpertConfig``: 256x256 nets, lr 1e-3, batch 100, fixed alpha 0.2, gamma
0.99, tau 0.005, one update per step) and ``--random-steps`` steps of uniform random actions
first. Every 10k steps it prints the deterministic return and the fraction of steps the cheetah
spends on its back (``mujoco_exp.posture``) over ``--episodes`` episodes. It tells a property of
the setting apart from a bug of our SAC: with 1000 random steps our expert runs (seeds 0 and 1)
ran on their backs.

    python benchmarks/halfcheetah_posture_anchor.py [--random-steps 1000] [--steps 60000]
                                                    [--seed 0] [--episodes 1]

Cost: about 60k steps in 15-17 minutes of one core of the project's 2-core machine.
"""

from __future__ import annotations

import argparse

import torch
from stable_baselines3 import SAC

from mujoco_exp.config import ExpertConfig
from mujoco_exp.envs import make_env
from mujoco_exp.posture import posture

ENV = "HalfCheetah-v5"
CHUNK = 10_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random-steps", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=60_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(1)
    ours = ExpertConfig(env=ENV, seed=args.seed, random_steps=args.random_steps)
    model = SAC(
        "MlpPolicy",
        make_env(ENV),
        learning_rate=ours.lr,
        buffer_size=ours.replay_size,
        learning_starts=ours.random_steps,
        batch_size=ours.batch_size,
        tau=ours.tau,
        gamma=ours.gamma,
        train_freq=1,
        gradient_steps=1,
        ent_coef=ours.alpha,
        policy_kwargs={"net_arch": [ours.hidden, ours.hidden]},
        seed=args.seed,
        device="cpu",
    )
    print(f"SB3 SAC on {ENV}, seed {args.seed}, {args.random_steps} random steps")
    print("  step  det. return  on its back")
    for done in range(CHUNK, args.steps + 1, CHUNK):
        model.learn(CHUNK, reset_num_timesteps=False)
        rows = posture(ENV, lambda obs: model.predict(obs, deterministic=True)[0], args.episodes)
        ret = sum(r.episode_return for r in rows) / len(rows)
        back = sum(r.on_back for r in rows) / len(rows)
        print(f"{done:>6} {ret:12.0f} {back:11.0%}", flush=True)


if __name__ == "__main__":
    main()
