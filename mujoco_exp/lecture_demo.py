"""``demo``: a live lecture demo of the paper's claim on a cheap task.

MaxEntIRL without bootstrapping and with ERB+EQB run side by side (one process each, so both
cores work) from the shipped expert, and the deterministic-return curves are redrawn as the
iterations finish: ``OUT/demo.png`` is rewritten after every poll and one status line is
printed. Both runs are ordinary resumable IRL run folders (``OUT/ENV-maxentirl/none/seed0``,
``.../erb+eqb/seed0``), so an interrupted demo continues where it stopped and
``report OUT`` tabulates it like any sweep.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from multiprocessing import get_context
from pathlib import Path

from mujoco_exp.config import DemoConfig, IRLConfig, validate
from mujoco_exp.figures import plot
from mujoco_exp.results import load_groups
from mujoco_exp.sweep import make_tasks, run_task
from toytree.errors import ConfigError, UserError


def demo_tasks(config: DemoConfig) -> list[IRLConfig]:
    base = IRLConfig(
        iterations=config.iterations, eval_episodes=config.eval_episodes, demos="x", out="x"
    )
    validate(base)
    demos = config.demos.format(env=config.env)
    if not Path(demos).is_file():
        raise UserError(f"demos {demos} not found (is the expert for {config.env} shipped?)")
    methods = [("maxentirl", "none"), ("maxentirl", "erb+eqb")]
    return make_tasks(base, [config.env], methods, [config.seed], demos, config.out)


def run_demo(config: DemoConfig, on_update: Callable[[Path, str], None] | None = None) -> Path:
    """Run both IRL runs in parallel processes and redraw ``OUT/demo.png`` every ``refresh``
    seconds; ``on_update(png, status)`` is called after each redraw (a notebook displays the
    picture there). Returns the PNG's path."""
    if config.refresh <= 0:  # iterations and eval episodes are checked by ``validate``
        raise ConfigError(f"--refresh must be positive, got {config.refresh}")
    tasks = demo_tasks(config)
    out = Path(config.out)
    if config.fresh:
        for task in tasks:  # our own run folders only: each holds a config.json
            if (Path(task.out) / "config.json").is_file():
                shutil.rmtree(task.out)
        (out / "demo.png").unlink(missing_ok=True)
    elif all(finished_iterations(task) >= config.iterations for task in tasks):
        raise UserError(
            f"{out} already holds a finished demo ({config.iterations} iterations "
            "each): pass --fresh to run it again, or choose another --out"
        )
    out.mkdir(parents=True, exist_ok=True)
    ctx = get_context("spawn")
    with ctx.Pool(len(tasks)) as pool:
        pending = pool.map_async(run_task, tasks)
        start = time.time()
        while True:
            finished = pending.ready()
            png, status = redraw(tasks, out, time.time() - start)
            if on_update is not None:
                on_update(png, status)
            if finished:
                break
            pending.wait(config.refresh)
        errors = [e for e in pending.get() if e]
        # Let the workers exit on their own: the with-block's terminate() kills them before
        # their semaphores are released, and Python warns of a leak at shutdown.
        pool.close()
        pool.join()
    if errors:
        raise UserError(errors[0])
    return png


def finished_iterations(task: IRLConfig) -> int:
    """Rows in a run folder's metrics.csv (0 for a run not started)."""
    metrics = Path(task.out) / "metrics.csv"
    if not metrics.is_file():
        return 0
    return max(len(metrics.read_text().splitlines()) - 1, 0)


def redraw(tasks: list[IRLConfig], out: Path, elapsed: float) -> tuple[Path, str]:
    """Draw what the runs have finished so far; returns (png path, one status line)."""
    started = [t.out for t in tasks if (Path(t.out) / "metrics.csv").exists()]
    groups = load_groups(started) if started else []
    parts = [
        f"{g.bootstrap}: iteration {g.det.shape[1]}, det return {g.det[0, -1]:.0f}" for g in groups
    ]
    status = f"[{elapsed:5.0f} s] " + ("; ".join(parts) if parts else "first iteration running")
    png = out / "demo.png"
    if groups:
        for path in plot(groups, out):
            path.replace(png)
    return png, status


def print_status(png: Path, status: str) -> None:
    print(f"{status}  (plot: {png})", flush=True)
