"""The paper's toy experiments: the tree grid (Figure 3) and shaky hands (Figure 2, right).

``run_experiments`` trains every configuration, two worker processes at a time, and returns
the tidy table behind ``curves.csv``: one row per (experiment, configuration, seed, iteration).
"""

from __future__ import annotations

import multiprocessing
import os
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from toytree.config import ToyConfig
from toytree.runs import train_lanes

TREE_METHODS = ("maxentirl", "erb", "erb+eqb")
SHAKY_METHODS = ("bc", "maxentirl", "erb", "erb+eqb")
COLUMNS = (
    "experiment",
    "branching",
    "depth",
    "shaky",
    "policy_lr",
    "method",
    "seed",
    "iteration",
    "return",
)


@dataclass(frozen=True)
class Job:
    """One method on one tree, for every seed and every eta_pi listed (trained side by side)."""

    experiment: str
    config: ToyConfig
    method: str
    policy_lrs: tuple[float, ...]
    seeds: tuple[int, ...]


@dataclass
class Curves:
    """Learning curves: one entry per (experiment, configuration, seed) curve in each column,
    and ``returns[k]`` the true return of curve k at iterations 0 .. I."""

    experiment: list[str]
    branching: np.ndarray
    depth: np.ndarray
    shaky: np.ndarray
    policy_lr: np.ndarray
    method: list[str]
    seed: np.ndarray
    returns: np.ndarray  # (curves, iterations + 1)

    def select(self, **where) -> np.ndarray:
        """The return curves (n, iterations + 1) whose columns equal the given values."""
        mask = np.ones(len(self.seed), dtype=bool)
        for name, value in where.items():
            column = getattr(self, name)
            if isinstance(value, float):
                mask &= np.isclose(np.asarray(column, dtype=float), value, rtol=1e-9, atol=0)
            else:
                mask &= np.asarray(column) == value
        return self.returns[mask]


def experiment_jobs(config: ToyConfig, seeds: Iterable[int]) -> list[Job]:
    """The tree grid (branching x eta_pi x method) and the shaky-hands methods."""
    seeds = tuple(seeds)
    jobs = [
        Job(
            "tree",
            config.with_(branching=b, shaky=0.0, parent_action=False),
            m,
            config.grid_policy_lrs,
            seeds,
        )
        for b in config.grid_branchings
        for m in TREE_METHODS
    ]
    shaky = config.with_(shaky=config.shaky_probability, parent_action=True)
    jobs += [Job("shaky", shaky, m, (config.shaky_policy_lr,), seeds) for m in SHAKY_METHODS]
    return jobs


_progress_queue = None


def _init_worker(queue) -> None:
    global _progress_queue
    _progress_queue = queue


def run_job(job: Job) -> np.ndarray:
    """Train a job's lanes (eta_pi major, seed minor); returns (lanes, iterations + 1)."""
    lrs = np.repeat(job.policy_lrs, len(job.seeds))
    seeds = np.tile(job.seeds, len(job.policy_lrs))
    ticks = [0]

    def tick() -> None:
        ticks[0] += 1
        if _progress_queue is not None and ticks[0] % 25 == 0:
            _progress_queue.put(25)

    with np.errstate(all="ignore"):  # a diverging run is reported from its NaN returns
        returns, _, _ = train_lanes(job.config, job.method, seeds, lrs, on_iteration=tick)
    if _progress_queue is not None:
        _progress_queue.put(ticks[0] % 25)
    return returns


def run_experiments(
    config: ToyConfig, seeds: Iterable[int], workers: int = 2, progress: bool = True
) -> Curves:
    """Run every job of ``experiment_jobs`` in ``workers`` processes, with a tqdm bar."""
    jobs = experiment_jobs(config, seeds)
    total = sum(j.config.iterations + 1 for j in jobs)
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    with (
        tqdm(total=total, desc="toytree", unit="it", disable=not progress) as bar,
        context.Pool(workers, initializer=_init_worker, initargs=(queue,)) as pool,
    ):
        pending = pool.map_async(run_job, jobs)
        while not pending.ready() or not queue.empty():
            try:
                bar.update(queue.get(timeout=0.1))
            except Exception:  # queue.Empty: nothing reported in the last 0.1 s
                pass
        results = pending.get()
    return collect_curves(jobs, results)


def collect_curves(jobs: list[Job], results: list[np.ndarray]) -> Curves:
    rows: dict[str, list] = {
        name: []
        for name in ("experiment", "branching", "depth", "shaky", "policy_lr", "method", "seed")
    }
    for job in jobs:
        for lr in job.policy_lrs:
            for seed in job.seeds:
                rows["experiment"].append(job.experiment)
                rows["branching"].append(job.config.branching)
                rows["depth"].append(job.config.depth)
                rows["shaky"].append(job.config.shaky)
                rows["policy_lr"].append(lr)
                rows["method"].append(job.method)
                rows["seed"].append(seed)
    return Curves(
        experiment=rows["experiment"],
        branching=np.array(rows["branching"]),
        depth=np.array(rows["depth"]),
        shaky=np.array(rows["shaky"], dtype=float),
        policy_lr=np.array(rows["policy_lr"], dtype=float),
        method=rows["method"],
        seed=np.array(rows["seed"]),
        returns=np.concatenate(results, axis=0),
    )


# ---- curves.csv ----------------------------------------------------------------------------


def write_curves(curves: Curves, path: str) -> None:
    """Write ``curves.csv`` atomically: a temporary file in the same folder, then a rename, so a
    failure never leaves a half-written or clobbered file."""
    n_iterations = curves.returns.shape[1]
    iteration = np.arange(n_iterations)
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as f:
        f.write(",".join(COLUMNS) + "\n")
        for k in range(len(curves.seed)):
            prefix = (
                f"{curves.experiment[k]},{curves.branching[k]},{curves.depth[k]},"
                f"{curves.shaky[k]:g},{curves.policy_lr[k]:g},{curves.method[k]},{curves.seed[k]},"
            )
            values = np.char.mod("%.6f", curves.returns[k])
            f.write("".join(prefix + f"{i},{v}\n" for i, v in zip(iteration, values, strict=True)))
    os.chmod(f.name, 0o644)
    os.replace(f.name, path)


def read_curves(path: str) -> Curves:
    """Read ``curves.csv``; ``ValueError`` with a one-line reason if it is missing or corrupt."""
    if not os.path.isfile(path):
        raise ValueError(f"no curves file at {path}")
    with open(path) as f:
        header = f.readline().strip()
        if header != ",".join(COLUMNS):
            raise ValueError(f"{path} is not a toytree curves.csv (header {header[:80]!r})")
        lines = f.read().split()
    if not lines:
        raise ValueError(f"{path} holds no curves")
    try:
        fields = np.array([line.split(",") for line in lines])
        if fields.ndim != 2 or fields.shape[1] != len(COLUMNS):
            raise ValueError
        iteration = fields[:, 7].astype(int)
        value = fields[:, 8].astype(float)
        ints = fields[:, [1, 2, 6]].astype(int)
        floats = fields[:, [3, 4]].astype(float)
    except ValueError:
        raise ValueError(f"{path} is corrupt (unparsable rows)") from None
    starts = np.flatnonzero(iteration == 0)
    n_iterations = int(iteration.max()) + 1
    if len(lines) != len(starts) * n_iterations or not np.array_equal(
        iteration, np.tile(np.arange(n_iterations), len(starts))
    ):
        raise ValueError(f"{path} is corrupt (every curve needs iterations 0..{n_iterations - 1})")
    if not np.isfinite(value).all():
        raise ValueError(f"{path} holds non-finite returns")
    return Curves(
        experiment=[str(x) for x in fields[starts, 0]],
        branching=ints[starts, 0],
        depth=ints[starts, 1],
        shaky=floats[starts, 0],
        policy_lr=floats[starts, 1],
        method=[str(x) for x in fields[starts, 5]],
        seed=ints[starts, 2],
        returns=value.reshape(len(starts), n_iterations),
    )
