"""A SAC agent living in its environment: act, store, one update per environment step.

Used by ``train-expert`` (true reward) and by the IRL loop (rewards relabelled in each batch).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from mujoco_exp.bounds import check_memory
from mujoco_exp.buffer import ReplayBuffer
from mujoco_exp.config import SACConfig
from mujoco_exp.envs import STREAM_TRAIN, dims, episode_seed, make_env
from mujoco_exp.integrity import same_stream
from mujoco_exp.sac import SAC, UpdateInfo
from toytree.errors import UserError

BatchFn = Callable[[], dict[str, torch.Tensor]]


class Learner:
    def __init__(self, config: SACConfig):
        self.config = config
        self.env = make_env(config.env)
        self.eval_env = make_env(config.env)
        self.obs_dim, self.act_dim, self.act_limit = dims(self.env)
        check_memory(config, self.obs_dim, self.act_dim)  # before the buffer is allocated
        self.sac = SAC(self.obs_dim, self.act_dim, self.act_limit, config)
        self.buffer = ReplayBuffer(self.obs_dim, self.act_dim, config.replay_size)
        self.rng = np.random.default_rng([config.seed, STREAM_TRAIN])
        self.total_steps = 0
        self.episodes = 0
        self.obs: np.ndarray | None = None  # None: the next step starts a new episode
        self.episode_return = 0.0
        self.finished_returns: list[float] = []

    def uniform_batch(self) -> dict[str, torch.Tensor]:
        """A plain SAC batch: rows drawn uniformly from the replay buffer, true rewards."""
        idx = self.buffer.sample_indices(self.config.batch_size, self.rng)
        return self.to_torch({k: v[idx] for k, v in self.buffer.data.items()})

    def to_torch(self, batch: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
        return {
            k: torch.from_numpy(np.ascontiguousarray(v)).to(self.sac.device)
            for k, v in batch.items()
        }

    def run(
        self, n_steps: int, batch_fn: BatchFn, on_update: Callable[[UpdateInfo], None] | None = None
    ) -> None:
        """``n_steps`` environment steps, each followed by one SAC update on ``batch_fn()``
        (updates start once the random-action phase is over)."""
        for _ in range(n_steps):
            if self.obs is None:
                self.obs, _ = self.env.reset(
                    seed=episode_seed(self.config.seed, STREAM_TRAIN, self.episodes)
                )
                self.episode_return = 0.0
            if self.total_steps < self.config.random_steps:
                action = self.rng.uniform(-self.act_limit, self.act_limit, self.act_dim)
            else:
                action = self.sac.act(self.obs, self.rng)
            next_obs, reward, terminated, truncated, _ = self.env.step(action)
            # done = terminated only: a time-limit truncation still bootstraps (Eq. 1).
            self.buffer.store(self.obs, action, reward, next_obs, terminated)
            self.total_steps += 1
            self.episode_return += float(reward)
            if terminated or truncated:
                self.episodes += 1
                self.finished_returns.append(self.episode_return)
                self.obs = None
            else:
                self.obs = next_obs
            if self.total_steps >= self.config.random_steps:
                info = self.sac.update(batch_fn())
                if on_update is not None:
                    on_update(info)

    def state_dict(self) -> dict:
        """Everything needed to continue exactly; call it between episodes (obs is None)."""
        return {
            "sac": self.sac.state_dict(),
            "buffer": self.buffer.state_dict(self.config.checkpoint_buffer),
            "rng": self.rng.bit_generator.state,
            "torch_rng": torch.get_rng_state(),
            "total_steps": self.total_steps,
            "episodes": self.episodes,
            "finished_returns": self.finished_returns[-100:],
        }

    def load_state_dict(self, state: dict) -> None:
        """Continue from ``state``; refuses (``UserError``) the state of another seed's run,
        even from a checkpoint too old to carry its run's identity (``mujoco_exp.integrity``)."""
        if not same_stream(state["rng"], self.config.seed, STREAM_TRAIN):
            raise UserError(
                f"the checkpoint holds the random stream of another seed than {self.config.seed}"
                " (it is another run's); nothing was changed"
            )
        self.sac.load_state_dict(state["sac"])
        self.buffer.load_state_dict(state["buffer"])
        self.rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        self.total_steps, self.episodes = state["total_steps"], state["episodes"]
        self.finished_returns = list(state["finished_returns"])
        self.obs = None
