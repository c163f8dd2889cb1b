"""Reward snapshots: the learned r(s) of an IRL run, saved at set iterations.

Finished runs are committed without their checkpoint, which held the only copy of the reward
net. A snapshot is the reward alone (a few tens of kB), small enough to commit with the run, so
that the reward can be judged later on its own: by training a fresh agent on it
(``mujoco_exp.transfer``) or by correlating it with the task's reward.

Snapshot k is r(s) after k reward updates, the reward SAC trains on in iteration k + 1
(``reward/iter0000.pt`` is the initialisation). It records what is needed to rebuild the net
and which run and env it came from, so a snapshot of another env is refused where it is read.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import torch

from mujoco_exp.nets import RewardNet
from mujoco_exp.run_folder import atomic_write_bytes
from toytree.errors import UserError

SNAPSHOT_DIR = "reward"
FORMAT = "mujoco_exp reward snapshot 1"


def snapshot_path(run_path: str | Path, iteration: int) -> Path:
    return Path(run_path) / SNAPSHOT_DIR / f"iter{iteration:04d}.pt"


def is_snapshot_iteration(iteration: int, every: int, last: int) -> bool:
    """The schedule of ``IRLConfig.reward_snapshot_every``: the initialisation, every
    ``every``-th iteration (none for 0) and the last."""
    return iteration == 0 or iteration == last or (every > 0 and iteration % every == 0)


def save_snapshot(
    run_path: str | Path, reward: RewardNet, meta: dict[str, Any], iteration: int
) -> Path:
    """Write r(s) after ``iteration`` reward updates (atomically: a reader sees all of it or
    nothing)."""
    path = snapshot_path(run_path, iteration)
    path.parent.mkdir(exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in reward.state_dict().items()}
    buf = io.BytesIO()
    torch.save({"format": FORMAT, **meta, "iteration": iteration, "state_dict": state}, buf)
    atomic_write_bytes(path, buf.getvalue())
    return path


def load_snapshot(path: str | Path, env: str | None = None) -> tuple[RewardNet, dict[str, Any]]:
    """The reward net of a snapshot file and its metadata; ``UserError`` (one line) for a
    missing or corrupt file, one of another format, or one learned on another env than
    ``env``."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"reward snapshot {path} does not exist")
    try:
        snap = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as e:  # any unpickling failure means the file is corrupt
        raise UserError(f"reward snapshot {path} is corrupt: {e}") from None
    if not isinstance(snap, dict) or snap.get("format") != FORMAT:
        raise UserError(f"{path} is not a reward snapshot of mujoco_exp")
    if env is not None and snap["env"] != env:
        raise UserError(f"reward snapshot {path} was learned on {snap['env']}, not on {env}")
    net = RewardNet(snap["obs_dim"], snap["hidden"], snap["clamp"], snap["structure"])
    try:
        net.load_state_dict(snap["state_dict"])
    except RuntimeError as e:
        raise UserError(f"reward snapshot {path} does not fit its own net: {e}") from None
    net.eval()
    return net, {k: v for k, v in snap.items() if k != "state_dict"}
