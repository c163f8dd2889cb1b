"""The learner's tables, Q(s, a), r(s, a) and the policy logits v_pi(s, a), for many lanes.

A lane is one independent learner (a seed, or a seed with its own eta_pi). Table rows exist
only for the (lane, node) pairs a lane has visited, so the tables grow with the states actually
seen. Finding a node's row is one gather in a dense int32 index over the heap ids (4 bytes per
inner node and lane: 3.3 MB for b = 15, depth 6, where a dense float table of Q alone would be
98 MB). Row 0 holds the initial values and is never updated: every unvisited node reads it.
"""

from __future__ import annotations

import numpy as np

from toytree.errors import ConfigError

INDEX_BYTES_LIMIT = 1 << 30


class Tables:
    """Q, r and v_pi rows for the visited (lane, node) pairs of ``n_lanes`` learners; the
    policy starts uniform (all logits 0)."""

    NAMES = ("q", "reward", "logits")

    def __init__(
        self,
        n_lanes: int,
        n_internal: int,
        n_actions: int,
        init_q: float,
        init_reward: float,
    ) -> None:
        if 4 * n_lanes * n_internal > INDEX_BYTES_LIMIT:
            raise ConfigError(
                f"a tree with {n_internal} inner nodes is too large for {n_lanes} learners"
            )
        self.n_internal = n_internal
        self.n_actions = n_actions
        self.init = {"q": init_q, "reward": init_reward, "logits": 0.0}
        self.index = np.zeros(n_lanes * n_internal, dtype=np.int32)
        self.lane_base = np.arange(n_lanes, dtype=np.int64) * n_internal
        self.n_rows = 1
        self._scratch = np.zeros(256, dtype=np.int64)
        for name in self.NAMES:
            setattr(self, name, np.full((256, n_actions), self.init[name]))

    def keys(self, lanes: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """Flat index keys of (lane, node) pairs (``lanes`` broadcast against ``nodes``)."""
        return self.lane_base[lanes] + nodes

    def rows(self, keys: np.ndarray) -> np.ndarray:
        """Row of each key; 0 (the initial values) where the lane has not visited the node."""
        return self.index[keys]

    def add(self, keys: np.ndarray) -> np.ndarray:
        """Rows of each key, creating rows (initial values) for the pairs never seen before."""
        rows = self.index[keys]
        new = np.unique(keys[rows == 0])
        if new.size:
            self.index[new] = np.arange(self.n_rows, self.n_rows + new.size, dtype=np.int32)
            self._grow(self.n_rows + new.size)
            rows = self.index[keys]
        return rows

    def distinct(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The distinct values of ``rows`` (in order of last appearance) and, for each entry,
        the position of its value among them: like ``np.unique(..., return_inverse=True)`` but
        without sorting, by scattering positions into a scratch array indexed by row."""
        positions = np.arange(len(rows))
        self._scratch[rows] = positions  # the last entry of each row wins
        representative = self._scratch[rows]
        is_first = representative == positions
        compact = np.cumsum(is_first) - 1
        return rows[is_first], compact[representative]

    def lane_rows(self, lane: int) -> tuple[np.ndarray, np.ndarray]:
        """The nodes a lane has visited (sorted) and their rows."""
        index = self.index[self.lane_base[lane] : self.lane_base[lane] + self.n_internal]
        nodes = np.flatnonzero(index)
        return nodes, index[nodes].astype(np.int64)

    def _grow(self, n_rows: int) -> None:
        capacity = len(self.q)
        if n_rows > capacity:
            capacity = max(n_rows, capacity + capacity // 4)  # 25% slack at most
            for name in self.NAMES:
                table = getattr(self, name)
                wider = np.full((capacity, self.n_actions), self.init[name])
                wider[: len(table)] = table
                setattr(self, name, wider)
            self._scratch = np.zeros(capacity, dtype=np.int64)
        self.n_rows = n_rows


class Replay:
    """Every transition each lane may sample, as table rows: the expert's demonstration first
    (a fixed prefix of ``n_expert`` slots), then every learner transition so far (a buffer that
    is never reset, as in f-IRL). Columns of ``data``: state row, action, next-state row (0 at
    a leaf, whose value is never used), done."""

    STATE, ACTION, NEXT, DONE = range(4)

    def __init__(self, expert: np.ndarray, capacity: int) -> None:
        n_lanes, self.n_expert, _ = expert.shape
        self.data = np.zeros((n_lanes, max(capacity, 2 * self.n_expert), 4), dtype=np.int32)
        self.data[:, : self.n_expert] = expert
        self.size = np.full(n_lanes, self.n_expert, dtype=np.int64)

    @property
    def capacity(self) -> int:
        return self.data.shape[1]

    def extend(self, valid: np.ndarray, transitions: np.ndarray) -> None:
        """Append, per lane, the transitions (lanes, k, 4) where ``valid`` (lanes, k)."""
        counts = valid.sum(axis=1)
        needed = int((self.size + counts).max())
        if needed > self.capacity:
            wider = np.zeros((len(self.data), max(needed, 2 * self.capacity), 4), dtype=np.int32)
            wider[:, : self.capacity] = self.data
            self.data = wider
        start = int(self.size[0])
        if valid.all() and (self.size == start).all():  # the same slice for every lane
            self.data[:, start : start + valid.shape[1]] = transitions
        else:
            position = self.size[:, None] + np.cumsum(valid, axis=1) - 1
            lane = np.broadcast_to(np.arange(len(valid))[:, None], valid.shape)
            self.data[lane[valid], position[valid]] = transitions[valid]
        self.size += counts

    def flat_index(self, lane_slot: np.ndarray) -> np.ndarray:
        """Rows of ``data.reshape(-1, 4)`` for slot numbers (lanes, k) of each lane."""
        return lane_slot + (np.arange(len(self.data)) * self.capacity)[:, None]
