"""Demonstrations: the file schema, ``demos`` (roll an expert out into it) and loading.

Schema, ``NAME.npz`` (N transitions, episodes one after another):

    obs          (N, obs_dim) float32   s_t
    actions      (N, act_dim) float32   a_t, the expert's action
    rewards      (N,)         float32   the true reward r_t (never used by IRL; for checks)
    next_obs     (N, obs_dim) float32   s_{t+1}
    next_actions (N, act_dim) float32   a'_E, the expert's action at s_{t+1} (EQB, Eq. 4-6)
    has_next_action (N,)      bool      False where no a'_E exists
    terminated   (N,)         bool      real termination at s_{t+1} (the critic's d)
    truncated    (N,)         bool      time limit reached at s_{t+1}
    episode      (N,)         int32     episode index 0..E-1

and ``NAME.json``: schema version, env id, dims, episodes, how actions were chosen, the
expert's returns (demo episodes, and a separate evaluation of at least 10 deterministic and 10
stochastic episodes, mean and std), the expert's training steps and seed, package versions.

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
import zipfile
from importlib import metadata
from pathlib import Path

import numpy as np

from mujoco_exp.config import DemosConfig
from mujoco_exp.envs import STREAM_DEMOS, episode_seed, evaluate, make_env
from mujoco_exp.expert import load_actor_file
from mujoco_exp.runs import atomic_write_bytes, atomic_write_json
from toytree.bounds import type_error
from toytree.errors import UserError

SCHEMA = "mujoco_exp.demos/1"
# The flag and index fields, whose dtype a file from elsewhere may get wrong (floats for
# booleans: a "terminated" of 7 would count as a termination).
FLAG_TYPES = (
    ("has_next_action", np.bool_, "bool"),
    ("terminated", np.bool_, "bool"),
    ("truncated", np.bool_, "bool"),
    ("episode", np.integer, "integers"),
)
FIELDS = {
    "obs": np.float32,
    "actions": np.float32,
    "rewards": np.float32,
    "next_obs": np.float32,
    "next_actions": np.float32,
    "has_next_action": bool,
    "terminated": bool,
    "truncated": bool,
    "episode": np.int32,
}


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
    to this schema by ``mujoco_exp.minari_io``), unchecked: ``check_demos`` checks them."""
    if path.startswith(MINARI_PREFIX):
        from mujoco_exp.minari_io import read_minari  # minari and h5py only when asked for

        return read_minari(path[len(MINARI_PREFIX) :])[0]
    p = Path(path)
    if not p.is_file():
        raise UserError(f"demos {path} not found")
    if not zipfile.is_zipfile(p):  # np.load would try it as a pickle and say so, confusingly
        raise UserError(f"demos {path} are corrupt: not an .npz (zip) file")
    try:
        with np.load(p) as f:
            data = {k: f[k] for k in FIELDS}
    except KeyError as e:
        raise UserError(f"demos {path} lack the field {e} (schema {SCHEMA})") from None
    except Exception as e:
        raise UserError(f"demos {path} are corrupt: {e}") from None
    return data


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


# The metadata a demo file's NAME.json holds (``record_demos``) that readers rely on, with
# their types: the env id, the sizes, the expert returns a report divides by.
METADATA_TYPES = {
    "env": str,
    "obs_dim": int,
    "act_dim": int,
    "episodes": int,
    "transitions": int,
    "demo_return_mean": float,
    "expert_det_return_mean": float,
}


def check_metadata(meta_path: Path, env_id: str, n_rows: int) -> None:
    """Refuse (``UserError``) a NAME.json beside the demos that is not a JSON object, holds one
    of ``METADATA_TYPES`` with another type (a return that is no finite number), names
    another env than ``env_id`` or counts other transitions than the file's ``n_rows``. Demos
    without a NAME.json are accepted (a report then needs ``--expert-return``)."""
    if not meta_path.is_file():
        return
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, ValueError) as e:
        raise UserError(f"demos metadata {meta_path} is unreadable: {e}") from None
    if not isinstance(meta, dict):
        raise UserError(f"demos metadata {meta_path} is not a JSON object")
    for key, kind in METADATA_TYPES.items():
        reason = type_error(kind, meta[key]) if key in meta else None
        if reason is not None:
            raise UserError(f"demos metadata {meta_path}: {key} {reason}")
    if meta.get("env", env_id) != env_id:
        raise UserError(f"demos metadata {meta_path} names the env {meta['env']}, not {env_id}")
    if meta.get("transitions", n_rows) != n_rows:
        raise UserError(
            f"demos metadata {meta_path} counts {meta['transitions']} transitions, the demos "
            f"hold {n_rows}: it describes another file"
        )


ACTION_SLACK = 1e-3  # relative: actions are tanh outputs, at most the bound itself


def check_demos(
    data: dict[str, np.ndarray],
    path: str,
    env_id: str,
    obs_dim: int,
    low: np.ndarray,
    high: np.ndarray,
) -> None:
    """Refuse (``UserError``, naming the first bad row) demos that do not fit the schema or
    the env: ragged fields, wrong dimensions, NaN or inf, episodes out of order, actions
    outside the action space (a file recorded with other bounds or units)."""
    missing = [k for k in FIELDS if k not in data]
    if missing:  # a dict from Python (files are read field by field)
        raise UserError(f"demos {path} lack the field {', '.join(missing)} (schema {SCHEMA})")
    n = len(data["obs"])
    lengths = {k: len(v) for k, v in data.items()}
    if any(length != n for length in lengths.values()):
        ragged = ", ".join(f"{k} {length}" for k, length in lengths.items() if length != n)
        raise UserError(f"demos {path} are corrupt: obs has {n} rows but {ragged}")
    for name, kind, what in FLAG_TYPES:
        if not np.issubdtype(data[name].dtype, kind):
            raise UserError(
                f"demos {path}: {name} is stored as {data[name].dtype}, not {what} "
                f"(schema {SCHEMA})"
            )
    act_dim = len(high)
    for name in ("obs", "next_obs", "actions", "next_actions"):
        if data[name].ndim != 2:
            raise UserError(f"demos {path} have {name} of shape {data[name].shape}, not ({n}, dim)")
    if data["obs"].shape[1] != obs_dim or data["actions"].shape[1] != act_dim:
        raise UserError(
            f"demos {path} have obs/action dims {data['obs'].shape[1]}/"
            f"{data['actions'].shape[1]}, but {env_id} has {obs_dim}/{act_dim}"
        )
    for name, like in (("next_obs", "obs"), ("next_actions", "actions")):
        if data[name].shape[1] != data[like].shape[1]:
            raise UserError(
                f"demos {path} are corrupt: {name} has {data[name].shape[1]} "
                f"columns, {like} {data[like].shape[1]}"
            )
    for name in ("obs", "next_obs", "actions", "next_actions"):
        bad = ~np.isfinite(data[name]).all(axis=1)
        if bad.any():
            raise UserError(f"demos {path}: {name} row {int(np.argmax(bad))} holds NaN or inf")
    for name in ("has_next_action", "terminated", "truncated", "episode"):
        if data[name].ndim != 1:
            raise UserError(f"demos {path} have {name} of shape {data[name].shape}, not ({n},)")
    episode = data["episode"]
    steps = np.diff(episode)
    if n and (episode[0] != 0 or ((steps != 0) & (steps != 1)).any()):
        row = 0 if episode[0] != 0 else int(np.argmax((steps != 0) & (steps != 1))) + 1
        raise UserError(
            f"demos {path}: episode ids must run 0, 1, 2, ... one episode after "
            f"another; row {row} has episode {episode[row]}"
            + (f" after {episode[row - 1]}" if row else "")
        )
    slack = ACTION_SLACK * np.maximum(np.abs(low), np.abs(high))
    for name in ("actions", "next_actions"):
        outside = ((data[name] < low - slack) | (data[name] > high + slack)).any(axis=1)
        if outside.any():
            row = int(np.argmax(outside))
            x = data[name][row]
            dim = int(np.argmax(np.maximum(low - x, x - high)))
            raise UserError(
                f"demos {path}: {name} row {row} is outside {env_id}'s action "
                f"space: {x[dim]:g} in dimension {dim}, bounds [{low[dim]:g}, "
                f"{high[dim]:g}]"
            )


# The two expert returns in a demo file's metadata: the demonstrations' own average return,
# which the paper's levels are shares of (its "Average Demonstration Performance", Table 2),
# and a separate evaluation of the expert's deterministic policy on fresh episodes.
DEMO_RETURN = "demo_return_mean"
EVALUATED_RETURN = "expert_det_return_mean"


def expert_return(path: str | Path, key: str = DEMO_RETURN) -> float | None:
    """The expert return ``key`` (``DEMO_RETURN`` or ``EVALUATED_RETURN``) in a demo file's
    metadata (``NAME.json`` beside ``NAME.npz``; either path may be given). None when absent."""
    meta = Path(path).with_suffix(".json")
    try:
        return float(json.loads(meta.read_text())[key])
    except (OSError, ValueError, KeyError, TypeError):  # TypeError: a .json that is a list
        return None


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
