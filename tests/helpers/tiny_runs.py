"""Settings and helpers shared by the tests that run mujoco_exp: the smallest IRL run (its
command-line arguments, and a small Python config), a command in its own process, the one-line
error it must end with, a folder's files, a disk filled up."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from mujoco_exp.config import IRLConfig

ROOT = Path(__file__).resolve().parents[2]
ENV = "InvertedPendulum-v5"  # action space [-3, 3], 4 observations
TINY = (
    "--expert-episodes 1 --iterations 1 --sac-steps 40 --random-steps 20 --batch-size 16 "
    "--hidden 16 --learner-episodes 1 --horizon 10 --eval-episodes 1"
).split()


def tiny(demos: str, out: Path, **kw) -> IRLConfig:
    """A small IRL run through the Python API (a hundred SAC steps, 2 learner episodes); ``kw``
    overrides any field."""
    base = dict(
        env=ENV,
        demos=demos,
        expert_episodes=2,
        iterations=1,
        sac_steps=120,
        random_steps=60,
        batch_size=32,
        hidden=32,
        learner_episodes=2,
        horizon=30,
        eval_episodes=1,
        disc_steps=3,
        disc_batch=16,
        out=str(out),
    )
    return IRLConfig(**{**base, **kw})


def run(argv: list[str], *prefix: str) -> tuple[subprocess.CompletedProcess, float]:
    """``python -m mujoco_exp ARGV`` (or ``python PREFIX... ARGV``) in the repository root;
    returns the finished process and its seconds."""
    start = time.time()
    done = subprocess.run(
        [sys.executable, *(prefix or ("-m", "mujoco_exp")), *argv],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=180,
    )
    return done, time.time() - start


def assert_one_error_line(
    done: subprocess.CompletedProcess, needle: str, prog: str = "mujoco_exp"
) -> None:
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith(f"{prog}: error: ") and needle in last, done.stderr


def snapshot(run_dir: Path) -> dict[str, bytes]:
    """Every file of a folder and its subfolders, by relative path."""
    return {
        str(p.relative_to(run_dir)): p.read_bytes()
        for p in sorted(run_dir.rglob("*"))
        if p.is_file()
    }


def fill(disk: Path) -> None:
    """Write zeros until the disk is full."""
    with open(disk / "filler", "wb") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError:
            pass
