"""Training runs: learning curves for many seeds at once, and single runs with snapshots."""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from toytree.config import ToyConfig
from toytree.errors import UserError
from toytree.learner import LaneLearner, make_tree
from toytree.updates import softmax_parts


class TrainingDiverged(UserError, ArithmeticError):
    """A learner produced a non-finite value (for example with a huge learning rate): the
    settings are out of the range where the method works, so it is reported like bad input."""


@dataclass(frozen=True)
class Snapshot:
    """One learner's tables at one iteration, for the nodes it had visited by then.

    ``nodes`` is sorted; ``q``, ``reward`` and ``logits`` have one row per node. Any other node
    still holds the initial values: ``policy(nodes)`` and ``values(name, nodes)`` fill them in.
    """

    iteration: int
    nodes: np.ndarray
    q: np.ndarray
    reward: np.ndarray
    logits: np.ndarray
    initial: dict[str, float]

    def values(self, name: str, nodes: Sequence[int] | np.ndarray) -> np.ndarray:
        """Table ``name`` (``q``, ``reward`` or ``logits``) at any nodes: (len(nodes), actions)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        table = getattr(self, name)
        at = np.minimum(np.searchsorted(self.nodes, nodes), len(self.nodes) - 1)
        seen = self.nodes[at] == nodes
        return np.where(seen[:, None], table[at], self.initial[name])

    def policy(self, nodes: Sequence[int] | np.ndarray) -> np.ndarray:
        """pi(.|node) of the softmax policy at any nodes: (len(nodes), actions)."""
        return softmax_parts(self.values("logits", nodes))[0]


@dataclass(frozen=True)
class TrainResult:
    """``returns[i]``: true return after iteration i (0: before learning); ``return_se``: its
    Monte-Carlo standard error (0 where exact); ``snapshots``: iteration -> Snapshot."""

    returns: np.ndarray
    return_se: np.ndarray
    snapshots: dict[int, Snapshot] = field(default_factory=dict)


def train_lanes(
    config: ToyConfig,
    method: str | Sequence[str],
    seeds: Iterable[int],
    policy_lrs: Sequence[float] | None = None,
    snapshot_iterations: Iterable[int] = (),
    on_iteration: Callable[[], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, list[dict[int, Snapshot]]]:
    """Train one learner per entry of ``seeds`` side by side; ``method`` and ``policy_lrs``
    may give each its own method and eta_pi.

    Returns (returns, standard errors), both (lanes, iterations + 1), and per lane the
    snapshots taken at ``snapshot_iterations``.
    """
    seeds = np.asarray(list(seeds), dtype=np.int64)
    learner = LaneLearner(config, method, seeds, policy_lrs)
    wanted = set(snapshot_iterations)
    returns = np.empty((len(seeds), config.iterations + 1))
    errors = np.empty_like(returns)
    snapshots: list[dict[int, Snapshot]] = [{} for _ in seeds]
    for i in range(config.iterations + 1):
        if i:
            learner.iteration()
        returns[:, i], errors[:, i] = learner.true_return()
        if not np.isfinite(returns[:, i]).all():
            raise TrainingDiverged(f"training produced NaN at iteration {i}")
        if i in wanted:
            for lane, taken in enumerate(snapshots):
                taken[i] = take_snapshot(learner, lane, i)
        if on_iteration is not None:
            on_iteration()
    t = learner.tables
    if not all(np.isfinite(getattr(t, name)[: t.n_rows]).all() for name in t.NAMES):
        raise TrainingDiverged("training produced non-finite table values")
    return returns, errors, snapshots


def take_snapshot(learner: LaneLearner, lane: int, iteration: int) -> Snapshot:
    nodes, rows = learner.tables.lane_rows(lane)
    t = learner.tables
    return Snapshot(
        iteration,
        nodes.copy(),
        t.q[rows].copy(),
        t.reward[rows].copy(),
        t.logits[rows].copy(),
        dict(t.init),
    )


def learning_curves(config: ToyConfig, method: str, seeds: Iterable[int]) -> np.ndarray:
    """True return per iteration, (n_seeds, iterations + 1); deterministic for given seeds.

    Results are cached (a copy is returned), so a slider moved back to a value it has shown
    before redraws at once."""
    return _cached_curves(config, method, tuple(int(s) for s in seeds)).copy()


@functools.lru_cache(maxsize=256)
def _cached_curves(config: ToyConfig, method: str, seeds: tuple[int, ...]) -> np.ndarray:
    return train_lanes(config, method, seeds)[0]


def train(
    config: ToyConfig, method: str, seed: int, snapshot_iterations: Iterable[int] = ()
) -> TrainResult:
    """One learner, with its tables recorded at ``snapshot_iterations`` (0 = before learning)."""
    returns, errors, snapshots = train_lanes(
        config, method, [seed], snapshot_iterations=snapshot_iterations
    )
    return TrainResult(returns[0], errors[0], snapshots[0])


def expert_return(config: ToyConfig) -> float:
    """The return of the expert's clean demonstration: every one of its ``depth`` actions is
    leftmost on the leftmost path, so it earns ``depth`` (the highest possible return)."""
    return float(make_tree(config).depth)
