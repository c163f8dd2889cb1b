"""The learner's tables, Q(s, a), r(s, a) and the policy logits v_pi(s, a), for many lanes.

A lane is one independent learner (a seed, or a seed with its own eta_pi). Rows exist only for
the (lane, node) pairs a lane has visited, so memory grows with the states actually seen; an
unvisited node reads the initial values. This keeps b = 15 (813,616 inner nodes, 12.2 million
(s, a) pairs per lane) cheap. Rows are found by binary search on sorted keys
``lane * n_internal + node``.
"""

from __future__ import annotations

import numpy as np


class Tables:
    """Q, r and v_pi rows for the visited (lane, node) pairs of ``n_lanes`` learners."""

    def __init__(
        self, n_internal: int, n_actions: int, init_q: float, init_reward: float, init_logit: float
    ) -> None:
        self.n_internal = n_internal
        self.n_actions = n_actions
        self.init = {"q": init_q, "reward": init_reward, "logits": init_logit}
        self._keys = np.empty(0, dtype=np.int64)  # sorted
        self._key_rows = np.empty(0, dtype=np.int64)
        self.n_rows = 0
        self.q = np.empty((0, n_actions))
        self.reward = np.empty((0, n_actions))
        self.logits = np.empty((0, n_actions))

    def rows(self, lanes: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """Row of each (lane, node), or -1 where that lane has not visited the node."""
        keys = lanes * self.n_internal + nodes
        if self.n_rows == 0:
            return np.full(keys.shape, -1, dtype=np.int64)
        at = np.minimum(np.searchsorted(self._keys, keys), self.n_rows - 1)
        return np.where(self._keys[at] == keys, self._key_rows[at], -1)

    def add(self, lanes: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """Rows of each (lane, node), creating initial rows for the ones never seen before."""
        found = self.rows(lanes, nodes)
        new_keys = np.unique((lanes * self.n_internal + nodes)[found < 0])
        if new_keys.size:
            new_rows = self.n_rows + np.arange(new_keys.size)
            at = np.searchsorted(self._keys, new_keys)
            self._keys = np.insert(self._keys, at, new_keys)
            self._key_rows = np.insert(self._key_rows, at, new_rows)
            self._grow(self.n_rows + new_keys.size)
            found = self.rows(lanes, nodes)
        return found

    def read(self, name: str, rows: np.ndarray) -> np.ndarray:
        """Table ``name`` (q, reward or logits) at ``rows``, initial values where a row is -1."""
        values = getattr(self, name)[np.maximum(rows, 0)]
        return np.where((rows >= 0)[..., None], values, self.init[name])

    def lane_rows(self, lane: int) -> tuple[np.ndarray, np.ndarray]:
        """The nodes a lane has visited (sorted) and their rows."""
        lo, hi = np.searchsorted(self._keys, [lane * self.n_internal, (lane + 1) * self.n_internal])
        return self._keys[lo:hi] - lane * self.n_internal, self._key_rows[lo:hi]

    def _grow(self, n_rows: int) -> None:
        if n_rows > len(self.q):
            capacity = max(n_rows, 2 * len(self.q), 64)
            for name, init in self.init.items():
                setattr(self, name, _extended(getattr(self, name), capacity, init))
        self.n_rows = n_rows


def _extended(table: np.ndarray, capacity: int, init: float) -> np.ndarray:
    out = np.full((capacity, table.shape[1]), init)
    out[: len(table)] = table
    return out


class Replay:
    """Every learner transition so far, per lane (a buffer that is never reset, as in f-IRL).

    Stored as rows: ``state`` and ``next_state`` index the Tables (``next_state`` is -1 at a
    leaf), so a SAC update needs no lookups. Lanes may hold different numbers of transitions.
    """

    FIELDS = ("state", "action", "next_state", "done")

    def __init__(self, n_lanes: int, capacity: int) -> None:
        self.size = np.zeros(n_lanes, dtype=np.int64)
        self.data = {
            name: np.zeros((n_lanes, capacity), dtype=bool if name == "done" else np.int64)
            for name in self.FIELDS
        }

    def extend(self, valid: np.ndarray, **columns: np.ndarray) -> None:
        """Append the ``valid`` entries of each lane's row of ``columns`` (shape (lanes, k))."""
        position = self.size[:, None] + np.cumsum(valid, axis=1) - 1
        lane = np.broadcast_to(np.arange(len(valid))[:, None], valid.shape)
        needed = int((self.size + valid.sum(axis=1)).max())
        if needed > self.data["state"].shape[1]:
            self._grow(needed)
        for name in self.FIELDS:
            self.data[name][lane[valid], position[valid]] = columns[name][valid]
        self.size += valid.sum(axis=1)

    def _grow(self, needed: int) -> None:
        capacity = max(needed, 2 * self.data["state"].shape[1])
        for name, column in self.data.items():
            wider = np.zeros((column.shape[0], capacity), dtype=column.dtype)
            wider[:, : column.shape[1]] = column
            self.data[name] = wider
