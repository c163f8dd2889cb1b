"""toytree speed: the full `figures` run, a slider redraw, and the per-transition autograd loop.

    python benchmarks/toytree_speed.py [--skip-figures]

Prints wall and CPU times, peak memory, and the speed-up of the vectorised learner over the
paper's own description (per transition, policy gradient by torch autograd). Measured on
whatever else the machine is doing: the load average is printed with the figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

from toytree import METHODS, ToyConfig, learning_curves
from toytree.autograd_loop import loop_sac_update
from toytree.learner import LaneLearner


def tree_rss_mb(root: int) -> float:
    """Resident memory of a process and all its descendants, from /proc."""
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        try:
            with open(f"/proc/{pid}/status") as f:
                total += next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))
            with open(f"/proc/{pid}/task/{pid}/children") as f:
                stack += [int(c) for c in f.read().split()]
        except (OSError, StopIteration):
            continue
    return total / 1024


def time_figures() -> None:
    with tempfile.TemporaryDirectory() as out:
        start, cpu0 = time.perf_counter(), os.times()
        process = subprocess.Popen(
            [sys.executable, "-m", "toytree", "figures", "--out", out],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        peak = [0.0]

        def sample() -> None:
            while process.poll() is None:
                peak[0] = max(peak[0], tree_rss_mb(process.pid))
                time.sleep(0.2)

        sampler = threading.Thread(target=sample)
        sampler.start()
        process.wait()
        sampler.join()
        wall, cpu1 = time.perf_counter() - start, os.times()
    cpu = cpu1.children_user + cpu1.children_system - cpu0.children_user - cpu0.children_system

    largest = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(
        f"figures, full settings (2 workers): exit {process.returncode}, "
        f"wall {wall:.1f} s, CPU {cpu:.1f} s, peak RSS all processes {peak[0]:.0f} MB, "
        f"largest process {largest:.0f} MB"
    )


def time_slider() -> None:
    config = ToyConfig()
    parts = []
    for method in METHODS:
        start, cpu = time.perf_counter(), time.process_time()
        learning_curves(config, method, range(5))
        parts.append(
            f"{method} {time.perf_counter() - start:.2f} s (CPU {time.process_time() - cpu:.2f})"
        )
    print(
        f"slider redraw, learning_curves(ToyConfig(), method, range(5)), "
        f"{config.iterations} iterations x n={config.sac_updates}: " + ", ".join(parts)
    )


def time_updates(updates: int = 200, loop_updates: int = 5) -> None:
    """Seconds per SAC update of one learner: vectorised (5 learners at once) vs the loop."""
    config = ToyConfig(policy_lr=1e-3)
    learner = LaneLearner(config, "erb+eqb", np.arange(5))
    for _ in range(100):
        learner.iteration()
    scale, offset = learner.slot_sampling()
    rng = np.random.default_rng(0)
    draws = [
        ((rng.random(scale.shape) * scale).astype(np.int64) + offset, rng.random(scale.size))
        for _ in range(updates)
    ]
    start = time.perf_counter()
    for slots, u_next in draws:
        learner.sac_update(slots, u_next)
    vectorised = (time.perf_counter() - start) / updates / learner.n_lanes
    t = learner.tables
    one = config.batch_size  # lane 0's transitions
    start = time.perf_counter()
    for slots, u_next in draws[:loop_updates]:
        batch = np.take(learner.replay.data.reshape(-1, 4), slots[0], axis=0)
        use_eqb = learner.eqb_slot[:one] & (batch[:, 3] == 0)
        loop_sac_update(
            t.q,
            t.reward,
            t.logits,
            batch,
            u_next[:one],
            use_eqb,
            learner.slot_lr[:one],
            config.q_lr,
            1.0,
            1.0,
            1.0,
        )
    loop = (time.perf_counter() - start) / loop_updates
    print(
        f"one SAC update of one learner (batch {one}, b={config.branching}): vectorised "
        f"{vectorised * 1e6:.0f} us (5 learners side by side), per-transition torch-autograd "
        f"loop {loop * 1e3:.1f} ms: {loop / vectorised:.0f}x faster"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-figures", action="store_true", help="skip the full figures run")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    time_updates()
    time_slider()
    if not args.skip_figures:
        time_figures()
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
