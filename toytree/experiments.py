"""The paper's toy experiments: the tree grid (Figure 2) and shaky hands (Figure 1, right).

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
from toytree.errors import UserError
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
    """Learners on one tree trained side by side: every method x eta_pi x seed listed."""

    experiment: str
    config: ToyConfig
    methods: tuple[str, ...]
    policy_lrs: tuple[float, ...]
    seeds: tuple[int, ...]

    def lanes(self) -> list[tuple[str, float, int]]:
        """(method, eta_pi, seed) of each lane, in lane order."""
        return [(m, lr, s) for m in self.methods for lr in self.policy_lrs for s in self.seeds]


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


def experiment_jobs(
    config: ToyConfig,
    seeds: Iterable[int],
    experiments: tuple[str, ...] = ("tree", "shaky"),
    shaky_changes: dict | None = None,
) -> list[Job]:
    """The tree grid (branching x eta_pi x method) and the shaky-hands methods;
    ``shaky_changes`` are ToyConfig fields changed in the shaky-hands experiment only."""
    seeds = tuple(seeds)
    jobs = []
    if "tree" in experiments:
        # one job per tree and method (15 learners each, a few hundred MB at most for b = 15);
        # the costliest first, so that two workers finish together
        jobs += [
            Job(
                "tree",
                config.with_(branching=b, shaky=0.0, parent_action=False),
                (m,),
                config.grid_policy_lrs,
                seeds,
            )
            for m in TREE_METHODS
            for b in sorted(config.grid_branchings, reverse=True)
        ]
    if "shaky" in experiments:
        shaky = config.with_(
            shaky=config.shaky_probability, parent_action=True, **(shaky_changes or {})
        )
        lr = (config.shaky_policy_lr,)
        jobs += [
            Job("shaky", shaky, TREE_METHODS, lr, seeds),
            Job("shaky", shaky, ("bc",), lr, seeds),
        ]
    return jobs


_progress_queue = None


def _init_worker(queue) -> None:
    global _progress_queue
    _progress_queue = queue


def run_job(job: Job) -> np.ndarray:
    """Train a job's lanes; returns (lanes, iterations + 1) in ``job.lanes()`` order."""
    methods, lrs, seeds = zip(*job.lanes(), strict=True)
    ticks = [0]

    def tick() -> None:
        ticks[0] += 1
        if _progress_queue is not None and ticks[0] % 25 == 0:
            _progress_queue.put(25)

    with np.errstate(all="ignore"):  # a diverging run is reported from its NaN returns
        returns, _, _ = train_lanes(job.config, methods, seeds, lrs, on_iteration=tick)
    if _progress_queue is not None:
        _progress_queue.put(ticks[0] % 25)
    return returns


def run_experiments(
    config: ToyConfig,
    seeds: Iterable[int],
    workers: int = 2,
    progress: bool = True,
    **which,
) -> Curves:
    """Run the jobs of ``experiment_jobs(config, seeds, **which)`` in ``workers`` processes,
    longest first, with a tqdm bar over iterations."""
    jobs = experiment_jobs(config, seeds, **which)
    total = sum(j.config.iterations + 1 for j in jobs)
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    with (
        tqdm(total=total, desc="toytree", unit="it", disable=not progress) as bar,
        context.Pool(workers, initializer=_init_worker, initargs=(queue,)) as pool,
    ):
        pending = pool.map_async(run_job, jobs, chunksize=1)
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
        for method, lr, seed in job.lanes():
            for key, value in zip(
                rows,
                (job.experiment, job.config.branching, job.config.depth, job.config.shaky, lr,
                 method, seed),
                strict=True,
            ):  # fmt: skip
                rows[key].append(value)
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


def merge(first: Curves, second: Curves) -> Curves:
    """The curves of both (same number of iterations)."""
    return Curves(
        first.experiment + second.experiment,
        *(
            np.concatenate([getattr(first, n), getattr(second, n)])
            for n in ("branching", "depth", "shaky", "policy_lr")
        ),
        first.method + second.method,
        np.concatenate([first.seed, second.seed]),
        np.concatenate([first.returns, second.returns]),
    )


def only(curves: Curves, experiment: str) -> Curves:
    """The curves of one experiment."""
    keep = np.flatnonzero(np.array(curves.experiment) == experiment)
    return Curves(
        [curves.experiment[k] for k in keep],
        *(getattr(curves, n)[keep] for n in ("branching", "depth", "shaky", "policy_lr")),
        [curves.method[k] for k in keep],
        curves.seed[keep],
        curves.returns[keep],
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
    """Read ``curves.csv``; ``UserError`` with a one-line reason if it is missing or corrupt."""
    if not os.path.isfile(path):
        raise UserError(f"no curves file at {path}")
    with open(path) as f:
        header = f.readline().strip()
        if header != ",".join(COLUMNS):
            raise UserError(f"{path} is not a toytree curves.csv (header {header[:80]!r})")
        lines = f.read().split()
    if not lines:
        raise UserError(f"{path} holds no curves")
    try:
        fields = np.array([line.split(",") for line in lines])
        if fields.ndim != 2 or fields.shape[1] != len(COLUMNS):
            raise ValueError
        iteration = fields[:, 7].astype(int)
        value = fields[:, 8].astype(float)
        ints = fields[:, [1, 2, 6]].astype(int)
        floats = fields[:, [3, 4]].astype(float)
    except ValueError:
        raise UserError(f"{path} is corrupt (unparsable rows)") from None
    starts = np.flatnonzero(iteration == 0)
    n_iterations = int(iteration.max()) + 1
    if len(lines) != len(starts) * n_iterations or not np.array_equal(
        iteration, np.tile(np.arange(n_iterations), len(starts))
    ):
        raise UserError(f"{path} is corrupt (every curve needs iterations 0..{n_iterations - 1})")
    if not np.isfinite(value).all():
        raise UserError(f"{path} holds non-finite returns")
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
