"""How much of a HalfCheetah-v5 episode an actor spends upside down.

SAC on HalfCheetah sometimes settles in a known local optimum: the cheetah flips onto its back
and runs that way, for returns of about 2000-3000 that more training does not lift. The torso's
pitch is ``qpos[2]`` (rooty, in radians, 0 upright at reset); the cheetah is on its back when
``|rooty| > pi / 2``. This script rolls an actor out deterministically and prints, per episode,
the return, the fraction of steps on its back and the mean forward velocity.

    python experts/halfcheetah_posture.py experts/HalfCheetah-v5/train/actor_best.pt [--episodes 3]
"""

from __future__ import annotations

import argparse

import numpy as np

from mujoco_exp.envs import episode_seed, make_env
from mujoco_exp.expert import load_actor_file
from toytree.configcli import run_cli
from toytree.errors import UserError

# The stream index of episode_seed, distinct from the ones training and demos use.
POSTURE_STREAM = 7


def fraction_on_back(pitches: np.ndarray) -> float:
    """Fraction of pitch angles (radians) with the torso past vertical: |pitch| > pi / 2."""
    return float(np.mean(np.abs(pitches) > np.pi / 2))


def posture(actor_path: str, episodes: int) -> list[tuple[float, float, float]]:
    """(return, fraction of steps on its back, mean x velocity) of deterministic episodes."""
    saved, actor = load_actor_file(actor_path)
    if saved["env"] != "HalfCheetah-v5":
        raise UserError(f"{actor_path} is an actor for {saved['env']}, not HalfCheetah-v5")
    env = make_env("HalfCheetah-v5")
    rows = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode_seed(0, POSTURE_STREAM, episode))
        total, pitches, speeds, done = 0.0, [], [], False
        while not done:
            obs, r, terminated, truncated, info = env.step(actor(obs, None))
            total += float(r)
            pitches.append(env.unwrapped.data.qpos[2])
            speeds.append(info["x_velocity"])
            done = terminated or truncated
        rows.append((total, fraction_on_back(np.array(pitches)), float(np.mean(speeds))))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("actor", help="an actor.pt written by train-expert")
    parser.add_argument("--episodes", type=int, default=3, help="deterministic episodes")
    args = parser.parse_args()
    if args.episodes < 1:
        raise UserError(f"--episodes must be at least 1, got {args.episodes}")
    for episode, (ret, on_back, speed) in enumerate(posture(args.actor, args.episodes)):
        print(
            f"episode {episode}: return {ret:.0f}, on its back {on_back:.0%} of steps, "
            f"mean x velocity {speed:.2f}"
        )


if __name__ == "__main__":
    raise SystemExit(run_cli("halfcheetah_posture", main))
