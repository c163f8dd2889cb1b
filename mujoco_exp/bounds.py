"""The table of bounds of every ``mujoco_exp`` config field, and the memory a run would need.

``config.validate`` checks each field against ``BOUNDS`` with ``toytree.bounds.check_fields``
(types from the annotations: integers, finite numbers), for the command lines and the Python
API alike; rules that tie two fields together stay in ``validate``. ``check_memory`` refuses,
before anything is allocated, a run whose replay buffer, networks and trajectories would not
fit in the memory this machine has available, and says its estimate.
"""

from __future__ import annotations

from typing import Any

from toytree.bounds import AT_LEAST_0, POSITIVE, SEED, Bound
from toytree.errors import UserError

BOUNDS: dict[str, Bound] = {
    # SAC (every config that trains)
    "seed": SEED,
    "hidden": POSITIVE,
    "lr": POSITIVE,
    "gamma": Bound(0, 1, open_high=True),
    "tau": Bound(0, 1, open_low=True),  # a polyak step: 1 copies the critic, more overshoots
    "alpha": POSITIVE,
    "batch_size": POSITIVE,
    "replay_size": POSITIVE,
    "random_steps": AT_LEAST_0,
    "eval_episodes": POSITIVE,
    "checkpoint_buffer": AT_LEAST_0,
    # train-expert, transfer
    "steps": POSITIVE,
    "eval_every": POSITIVE,
    "checkpoint_every": POSITIVE,
    "checkpoint_minutes": POSITIVE,
    # demos
    "episodes": POSITIVE,
    # irl (the bootstrapping's own fields: toytree.bootstrapping.BOUNDS)
    "eqb_anneal": AT_LEAST_0,
    "expert_fraction_decay": AT_LEAST_0,
    "expert_episodes": POSITIVE,
    "iterations": POSITIVE,
    "sac_steps": POSITIVE,
    "learner_episodes": POSITIVE,
    "horizon": POSITIVE,
    "reward_hidden": POSITIVE,
    "reward_lr": POSITIVE,
    "reward_weight_decay": AT_LEAST_0,
    "reward_clamp": POSITIVE,  # r(s) in [-c, c]: c <= 0 leaves no reward to learn
    "reward_snapshot_every": AT_LEAST_0,
    "disc_blocks": POSITIVE,
    "disc_steps": POSITIVE,
    "disc_batch": POSITIVE,
    "disc_lr": POSITIVE,
    # demo
    "refresh": POSITIVE,
}

FLOAT_BYTES = 4  # everything a run allocates in bulk is float32
# Parameters of a net are held 4 times over: weights, gradients and Adam's two moments.
PARAMETER_COPIES = 4


# The knobs that size each part, for the message that refuses a run too large.
PART_FLAGS = {
    "replay buffer": "--replay-size",
    "actor and critics": "--hidden",
    "reward net": "--reward-hidden",
    "trajectories": "--horizon or --learner-episodes",
}


def mlp_parameters(sizes: list[int]) -> int:
    return sum((a + 1) * b for a, b in zip(sizes, sizes[1:], strict=False))


def memory_estimate(config: Any, obs_dim: int, act_dim: int) -> dict[str, int]:
    """Bytes a run of ``config`` allocates, by what allocates them (an estimate from below)."""
    row = 2 * obs_dim + act_dim + 2  # obs, next_obs, act, rew, done
    h = config.hidden
    actor = mlp_parameters([obs_dim, h, h, 2 * act_dim])
    critics = 2 * mlp_parameters([obs_dim + act_dim, h, h, 1])  # and as many target critics
    parts = {
        "replay buffer": config.replay_size * row * FLOAT_BYTES,
        "actor and critics": (actor + 2 * critics) * PARAMETER_COPIES * FLOAT_BYTES,
    }
    if hasattr(config, "horizon"):  # irl: the learner's trajectories and r(s) over them
        states = config.learner_episodes * config.horizon
        r = config.reward_hidden
        parts["reward net"] = mlp_parameters([obs_dim, r, r, 1]) * PARAMETER_COPIES * FLOAT_BYTES
        parts["trajectories"] = states * (obs_dim + 3 * r) * FLOAT_BYTES
    return parts


def available_memory() -> int:
    import psutil

    return int(psutil.virtual_memory().available)


def check_memory(config: Any, obs_dim: int, act_dim: int) -> None:
    """Refuse (``UserError``) a run whose ``memory_estimate`` exceeds the available memory."""
    parts = memory_estimate(config, obs_dim, act_dim)
    need, have = sum(parts.values()), available_memory()
    if need > have:
        largest = max(parts, key=parts.__getitem__)
        raise UserError(
            f"this run needs about {need / 2**30:.1f} GiB of memory ({largest} "
            f"{parts[largest] / 2**30:.1f} GiB), more than the {have / 2**30:.1f} GiB "
            f"available; lower {PART_FLAGS[largest]}"
        )
