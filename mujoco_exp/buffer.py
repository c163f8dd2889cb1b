"""The learner's replay buffer: a numpy ring buffer of (s, a, r, s', d) transitions.

``done`` is 1 only on real termination; a time-limit truncation is stored with done = 0 so the
critic still bootstraps through it (Eq. 1). Checkpoints store the buffer compactly: transitions
in chronological order, ``next_obs`` kept only where it is not the next row's ``obs`` (episode
ends), which halves its size.
"""

from __future__ import annotations

import numpy as np
import torch


class ReplayBuffer:
    def __init__(self, obs_dim: int, act_dim: int, capacity: int):
        self.capacity = capacity
        self.data = {
            "obs": np.zeros((capacity, obs_dim), np.float32),
            "act": np.zeros((capacity, act_dim), np.float32),
            "rew": np.zeros(capacity, np.float32),
            "next_obs": np.zeros((capacity, obs_dim), np.float32),
            "done": np.zeros(capacity, np.float32),
        }
        self.ptr = 0
        self.size = 0

    def store(
        self, obs: np.ndarray, act: np.ndarray, rew: float, next_obs: np.ndarray, terminated: bool
    ) -> None:
        i = self.ptr
        d = self.data
        d["obs"][i], d["act"][i], d["rew"][i] = obs, act, rew
        d["next_obs"][i], d["done"][i] = next_obs, float(terminated)
        self.ptr = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample_indices(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return rng.integers(0, self.size, size=n)

    def chronological(self, keep: int = 0) -> np.ndarray:
        """Indices of the newest ``keep`` transitions (all when 0), oldest first."""
        n = self.size if keep <= 0 else min(keep, self.size)
        return (self.ptr - n + np.arange(n)) % self.capacity

    def state_dict(self, keep: int = 0) -> dict[str, torch.Tensor]:
        """Tensors, not arrays: torch.save pickles numpy arrays about 1.5x larger."""
        idx = self.chronological(keep)
        d = {k: self.data[k][idx] for k in ("obs", "act", "rew")}
        d["done"] = self.data["done"][idx].astype(bool)
        next_obs = self.data["next_obs"][idx]
        follows = np.zeros(len(idx), bool)
        follows[:-1] = (next_obs[:-1] == d["obs"][1:]).all(1)
        d["break_rows"] = np.flatnonzero(~follows)
        d["break_next_obs"] = next_obs[~follows]
        return {k: torch.from_numpy(v) for k, v in d.items()}

    def load_state_dict(self, state: dict) -> None:
        state = {k: np.asarray(v) for k, v in state.items()}
        n = len(state["obs"])
        if n > self.capacity:
            raise ValueError(f"checkpoint buffer holds {n} transitions, capacity {self.capacity}")
        for k in ("obs", "act", "rew", "done"):
            self.data[k][:n] = state[k]
        next_obs = self.data["next_obs"]
        next_obs[: n - 1] = state["obs"][1:]
        next_obs[state["break_rows"]] = state["break_next_obs"]
        self.ptr, self.size = n % self.capacity, n
