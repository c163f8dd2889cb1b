"""Settings and helpers shared by the tests that run the mujoco_exp command line: the smallest
IRL run, a command in its own process, the one-line error it must end with."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = "InvertedPendulum-v5"  # action space [-3, 3], 4 observations
TINY = (
    "--expert-episodes 1 --iterations 1 --sac-steps 40 --random-steps 20 --batch-size 16 "
    "--hidden 16 --learner-episodes 1 --horizon 10 --eval-episodes 1"
).split()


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
