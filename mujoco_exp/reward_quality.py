"""Reward quality without training: how a learned r(s) ranks states against the task's reward.

One fixed set of states, built once and committed (``reward-states``), from three policies:
the expert's demonstrations, a uniformly random policy and a middling policy (an actor at
about half the expert's return). Each state s comes with the reward the task paid on the
transition that arrived in s. ``reward-quality`` then gives, for every reward snapshot, the
Pearson and Spearman correlation of r(s) with that reward, within each policy's states and over
all of them.

Why these states: a learned reward is used on the states the learner visits, which during IRL
run from random to expert-like; one policy alone would leave the ranking between them unseen.
What the numbers can tell: whether r(s) orders states as the task does, within a policy's
states (the finer test: Hopper's reward is mostly forward velocity, which the state holds) and
across policies (the coarse test: pooled, it is dominated by the expert-vs-rest gap, which a
discriminator-like reward passes by separating the expert's states from the rest). What they
cannot tell: an IRL reward is identified at best up to shaping and scale, and a shaped reward
(r + gamma Phi(s') - Phi(s)) trains the same policies with other correlations; a reward can
also rank these states well and still be exploitable on states none of these policies visits.
Only training on it (``mujoco_exp.transfer``) says what a reward teaches.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import torch
from scipy import stats

from mujoco_exp.demos import read_demos
from mujoco_exp.envs import episode_seed, make_env
from mujoco_exp.expert import load_actor_file
from mujoco_exp.run_folder import atomic_write_bytes
from mujoco_exp.snapshots import SNAPSHOT_DIR, load_snapshot
from toytree.errors import UserError

SOURCES = ("expert", "random", "middling")
STREAM_STATES = 11


def rollout_arrivals(
    env_id: str, policy, episodes: int, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """States s' of ``episodes`` episodes and the reward paid on arriving in each."""
    env = make_env(env_id)
    states, rewards = [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=episode_seed(seed, STREAM_STATES, k))
        done = False
        while not done:
            obs, r, terminated, truncated, _ = env.step(policy(obs))
            states.append(obs)
            rewards.append(r)
            done = terminated or truncated
    return np.asarray(states, np.float32), np.asarray(rewards, np.float32)


def build_state_set(
    env_id: str, demos: str, middling_actor: str, out: str | Path, episodes: int = 5, seed: int = 0
) -> dict[str, int]:
    """Write the state set (``out``, an .npz, with a .json beside it saying how it was made);
    returns the number of states per source."""
    data = read_demos(demos)
    meta, middling = load_actor_file(middling_actor)
    if meta["env"] != env_id:
        raise UserError(f"{middling_actor} acts in {meta['env']}, not in {env_id}")
    rng = np.random.default_rng([seed, STREAM_STATES])
    env = make_env(env_id)
    random_policy = lambda _obs: rng.uniform(env.action_space.low, env.action_space.high)  # noqa: E731
    parts = {
        "expert": (data["next_obs"], data["rewards"]),
        # Random episodes end after some 20-100 steps; ten times as many give a comparable count.
        "random": rollout_arrivals(env_id, random_policy, 20 * episodes, seed),
        "middling": rollout_arrivals(env_id, lambda o: middling(o, None), episodes, seed + 1),
    }
    obs = np.concatenate([p[0] for p in parts.values()])
    reward = np.concatenate([p[1] for p in parts.values()])
    source = np.concatenate([np.full(len(p[0]), i) for i, p in enumerate(parts.values())])
    out = Path(out)
    buf = io.BytesIO()
    np.savez_compressed(buf, obs=obs, reward=reward, source=source)
    atomic_write_bytes(out, buf.getvalue())
    counts = {name: int(len(p[0])) for name, p in parts.items()}
    info = {
        "env": env_id,
        "sources": list(SOURCES),
        "counts": counts,
        "demos": demos,
        "middling_actor": middling_actor,
        "middling_actor_steps": int(meta["total_steps"]),
        "random_episodes": 20 * episodes,
        "middling_episodes": episodes,
        "seed": seed,
        "reward": "the task's reward on the transition that arrived in each state",
    }
    atomic_write_bytes(out.with_suffix(".json"), (json.dumps(info, indent=2) + "\n").encode())
    return counts


def load_state_set(path: str | Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path) as f:
            return {k: f[k] for k in ("obs", "reward", "source")}
    except (OSError, ValueError, KeyError) as e:
        raise UserError(f"state set {path} is missing or corrupt: {e}") from None


def correlations(net: torch.nn.Module, states: dict[str, np.ndarray]) -> dict[str, tuple]:
    """(Pearson, Spearman) of r(s) with the task's reward, per source and over all states."""
    with torch.no_grad():
        r = net(torch.as_tensor(states["obs"])).numpy().astype(np.float64)
    task = states["reward"].astype(np.float64)
    out = {}
    groups = {name: states["source"] == i for i, name in enumerate(SOURCES)}
    for name, rows in {**groups, "all": np.ones(len(r), bool)}.items():
        if r[rows].std() == 0:  # a clamped or constant reward has no ranking to correlate
            out[name] = (float("nan"), float("nan"))
            continue
        out[name] = (
            float(stats.pearsonr(r[rows], task[rows])[0]),
            float(stats.spearmanr(r[rows], task[rows])[0]),
        )
    return out


def quality_table(roots: list[str], states_path: str) -> list[str]:
    """Markdown rows: every snapshot under ``roots`` with its correlations."""
    states = load_state_set(states_path)
    snapshots = sorted(
        (Path(root), p) for root in roots for p in Path(root).rglob(f"{SNAPSHOT_DIR}/iter*.pt")
    )
    if not snapshots:
        raise UserError(f"no reward snapshots ({SNAPSHOT_DIR}/iter*.pt) under {', '.join(roots)}")
    head = " | ".join(f"{s} (Pearson / Spearman)" for s in (*SOURCES, "all"))
    lines = [f"| snapshot | iteration | {head} |", "| --- | --- |" + " --- |" * 4]
    for root, path in snapshots:
        net, meta = load_snapshot(path)
        cells = " | ".join(f"{p:+.2f} / {s:+.2f}" for p, s in correlations(net, states).values())
        run = path.parent.parent.relative_to(root)
        lines.append(f"| {root.name}/{run} | {meta['iteration']} | {cells} |")
    return lines
