"""Demonstrations: ``demos`` (roll an expert out into a demo file), reading demos from a file
or a Minari dataset, and their rows as the replay buffer's expert transitions.

The file's schema, its reader and its checks are ``mujoco_exp.demos_file``; Minari datasets
are ``mujoco_exp.minari_io``.

The next action of the last step. Inside an episode a'_E is the next row's action. At a
time-limit truncation the episode ends but s_{t+1} is an ordinary state the expert could act
in, so ``demos`` asks the expert for its action at s_{t+1} (chosen the same way as the demo's
actions) and stores it: every truncated transition gets a real a'_E, and EQB applies to it
like to any other expert row. After a real termination no next action exists
(has_next_action = False); the target there is y = r because d = 1, so nothing is lost.
Files from elsewhere may mark rows has_next_action = False; those expert rows get SAC's
target (Eq. 1) instead of EQB's.
"""

from __future__ import annotations

import io
import json
import platform
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np

from mujoco_exp.config import DemosConfig
from mujoco_exp.demos_file import FIELDS, SCHEMA, check_demos, check_metadata, read_demos_file
from mujoco_exp.envs import STREAM_DEMOS, episode_seed, evaluate, make_env
from mujoco_exp.expert import load_actor_file
from mujoco_exp.run_folder import atomic_write_bytes, atomic_write_json
from toytree.errors import UserError


def package_versions() -> dict[str, str]:
    names = ("numpy", "torch", "gymnasium", "mujoco")
    return {"python": platform.python_version(), **{n: metadata.version(n) for n in names}}


def record_demos(config: DemosConfig) -> dict:
    """Roll the expert out for ``config.episodes`` episodes; write the .npz and .json."""
    out = Path(config.out)
    try:  # before the rollouts, so an unwritable --out costs nothing
        out.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out.parent):
            pass
    except OSError as e:
        raise UserError(f"cannot write demos to {out.parent}: {e.strerror or e}") from None
    saved, actor = load_actor_file(config.expert)
    env = make_env(saved["env"])
    rng = np.random.default_rng([config.seed, STREAM_DEMOS]) if config.stochastic else None
    rows: dict[str, list] = {k: [] for k in FIELDS}
    returns = []
    for ep in range(config.episodes):
        obs, _ = env.reset(seed=episode_seed(config.seed, STREAM_DEMOS, ep))
        action = actor(obs, rng)
        total, done = 0.0, False
        while not done:
            next_obs, r, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
            next_action = actor(next_obs, rng) if not terminated else np.zeros_like(action)
            for k, v in zip(
                FIELDS,
                (obs, action, r, next_obs, next_action, not terminated, terminated, truncated, ep),
                strict=True,
            ):
                rows[k].append(v)
            total += float(r)
            obs, action = next_obs, next_action
        returns.append(total)
    arrays = {
        k: np.asarray(v, dtype=t) for (k, v), t in zip(rows.items(), FIELDS.values(), strict=True)
    }
    evaluation = evaluate(env, actor, config.seed + 1, config.eval_episodes, 0)
    meta = {
        "schema": SCHEMA,
        "env": saved["env"],
        "obs_dim": int(arrays["obs"].shape[1]),
        "act_dim": int(arrays["actions"].shape[1]),
        "episodes": config.episodes,
        "transitions": len(arrays["obs"]),
        "actions": "stochastic" if config.stochastic else "deterministic (tanh of the mean)",
        "demo_return_mean": float(np.mean(returns)),
        "demo_return_std": float(np.std(returns)),
        "eval_episodes": config.eval_episodes,
        **{f"expert_{k}": v for k, v in evaluation.items()},
        "expert_training_steps": int(saved["total_steps"]),
        "expert_actor": str(config.expert),
        "expert_training_config": _training_config(config.expert),
        "seed": config.seed,
        "versions": package_versions(),
    }
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(out, buf.getvalue())
    atomic_write_json(out.with_suffix(".json"), meta)
    return meta


def _training_config(actor_path: str) -> dict | None:
    """The train-expert config.json beside an actor.pt (seed, hyperparameters), if present."""
    path = Path(actor_path).parent / "config.json"
    return json.loads(path.read_text()) if path.exists() else None


MINARI_PREFIX = "minari:"  # --demos minari:NAME reads the Minari dataset NAME


def read_demos(path: str) -> dict[str, np.ndarray]:
    """Every field of a demo file, or of the Minari dataset NAME for ``minari:NAME`` (converted
    to the file's schema by ``mujoco_exp.minari_io``), unchecked: ``check_demos`` checks them."""
    if path.startswith(MINARI_PREFIX):
        from mujoco_exp.minari_io import read_minari  # minari and h5py only when asked for

        return read_minari(path[len(MINARI_PREFIX) :])[0]
    return read_demos_file(path)


def load_demos(path: str, env_id: str, n_episodes: int) -> dict[str, np.ndarray]:
    """The first ``n_episodes`` episodes of a demo file (or ``minari:NAME``), checked against
    the env's dimensions."""
    data = read_demos(path)
    env = make_env(env_id)
    space = env.action_space
    check_demos(data, path, env_id, env.observation_space.shape[0], space.low, space.high)
    n = len(data["obs"])
    if not path.startswith(MINARI_PREFIX):
        check_metadata(Path(path).with_suffix(".json"), env_id, n)
    available = int(data["episode"].max()) + 1 if n else 0
    if available < n_episodes:
        raise UserError(f"demos {path} hold {available} episodes, {n_episodes} requested")
    keep = data["episode"] < n_episodes
    return {k: v[keep] for k, v in data.items()}


def expert_transitions(demos: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Demo rows in the replay buffer's field names, plus a'_E and its existence flag."""
    return {
        "obs": demos["obs"],
        "act": demos["actions"],
        "rew": np.zeros(len(demos["obs"]), np.float32),  # relabelled in every batch
        "next_obs": demos["next_obs"],
        "done": demos["terminated"].astype(np.float32),
        "next_act_expert": demos["next_actions"],
        "has_next_action": demos["has_next_action"],
    }


def smoke_demos(folder: str | Path, env_id: str, episodes: int) -> str:
    """Demos of a barely trained expert (a few hundred SAC steps), for tests and CI smoke runs
    where only the plumbing matters; returns the .npz path."""
    from mujoco_exp.config import ExpertConfig
    from mujoco_exp.expert import train_expert

    folder = Path(folder)
    train_expert(
        ExpertConfig(
            env=env_id,
            steps=150,
            random_steps=100,
            hidden=16,
            eval_every=150,
            eval_episodes=1,
            out=str(folder / "expert"),
        )
    )
    path = folder / "demos.npz"
    record_demos(
        DemosConfig(
            expert=str(folder / "expert" / "actor.pt"),
            episodes=episodes,
            eval_episodes=1,
            out=str(path),
        )
    )
    return str(path)
