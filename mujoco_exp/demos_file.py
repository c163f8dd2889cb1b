"""The demo file: its schema, reading it, and the checks of its fields and its metadata.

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

``mujoco_exp.demos`` writes these files; ``mujoco_exp.minari_io`` converts them to and from
Minari datasets.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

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


def read_demos_file(path: str) -> dict[str, np.ndarray]:
    """Every field of the demo file ``path``, unchecked: ``check_demos`` checks them."""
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
