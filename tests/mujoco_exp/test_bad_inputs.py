"""Bad input to ``python -m mujoco_exp``, each case in its own process: exit code 2, one line on
stderr naming the problem, no traceback, nothing already written lost or overwritten.
(``python -m toytree``'s cases are in tests/toytree/test_cli.py; the Python API's at the end.)"""

from __future__ import annotations

import json
import math
import os
import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from mujoco_exp.cli import main
from mujoco_exp.config import IRLConfig
from mujoco_exp.demos import load_demos, smoke_demos
from mujoco_exp.demos_file import FIELDS
from mujoco_exp.guards import Q_MARGIN, check_q_bound, q_bound
from mujoco_exp.sweep import check_ray_address
from tests.helpers.tiny_runs import ENV, TINY, assert_one_error_line, run, snapshot
from toytree.config import ToyConfig
from toytree.errors import ConfigError, UserError

# Replaces the per-row diagnostics' mean Q by 1e12: a critic diverging without a NaN.
DIVERGING = (
    "import sys, mujoco_exp.irl as irl; means = irl.row_means; "
    "irl.row_means = lambda sums: {**means(sums), 'learner_q': 1e12}; "
    "from mujoco_exp.cli import main; sys.exit(main(sys.argv[1:]))"
)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Good demos and one finished one-iteration run, made once."""
    root = tmp_path_factory.mktemp("bad_inputs")
    demos = smoke_demos(root, ENV, episodes=2)
    assert main(["irl", "--env", ENV, "--demos", demos, "--out", str(root / "run"), *TINY]) == 0
    return root


def irl(demos: str | Path, out: str | Path, *extra: str) -> list[str]:
    return ["irl", "--env", ENV, "--demos", str(demos), "--out", str(out), *TINY, *extra]


def bad_demos(folder: Path, name: str, change) -> Path:
    with np.load(folder / "demos.npz") as f:
        data = {k: f[k].copy() for k in FIELDS}
    change(data)
    path = folder / f"{name}.npz"
    np.savez(path, **data)
    return path


def nan_obs(data: dict[str, np.ndarray]) -> None:
    data["obs"][3, 1] = np.nan


def unwritable(folder: Path) -> Path:
    """A folder this process cannot write: a read-only one, or for root (who writes anywhere)
    a place in sysfs, where creating files is refused the same way."""
    if os.geteuid() == 0:
        return Path("/sys/mujoco-exp-test-run")
    path = folder / "read-only"
    path.mkdir(exist_ok=True)
    path.chmod(0o555)
    return path


def cases(folder: Path) -> list[tuple[list[str], str]]:
    """(argv, the text its one error line must contain); demos files made here."""
    demos = folder / "demos.npz"
    n = len(np.load(demos)["obs"])
    (folder / "a-file").write_text("not a folder\n")
    (folder / "corrupt.npz").write_bytes(b"not a zip file")

    def inf_next_obs(d):
        d["next_obs"][5, 0] = np.inf

    def short_actions(d):
        d["actions"] = d["actions"][:-1]

    def episodes_swapped(d):
        d["episode"] = 1 - d["episode"]

    def actions_5x(d):
        d["actions"][7] = 15.0  # 5x the bound 3

    new = folder / "new-run"
    return [
        (irl(demos, "/proc/nope/x"), "cannot write the run folder /proc/nope/x"),
        (irl(demos, unwritable(folder)), "cannot write the run folder"),
        (irl(demos, folder / "a-file"), "is a file, not a folder"),
        (irl(demos, ""), "--out is required"),
        (irl(bad_demos(folder, "nan", nan_obs), new), "obs row 3 holds NaN or inf"),
        (irl(bad_demos(folder, "inf", inf_next_obs), new), "next_obs row 5 holds NaN or inf"),
        (
            irl(bad_demos(folder, "short", short_actions), new),
            f"obs has {n} rows but actions {n - 1}",
        ),
        (
            irl(bad_demos(folder, "order", episodes_swapped), new),
            "episode ids must run 0, 1, 2, ... one episode after another; row 0 has episode 1",
        ),
        (
            irl(bad_demos(folder, "5x", actions_5x), new),
            f"actions row 7 is outside {ENV}'s action space: 15 in dimension 0, bounds [-3, 3]",
        ),
        (irl(folder / "missing.npz", new), "missing.npz not found"),
        (irl(folder / "corrupt.npz", new), "corrupt.npz are corrupt"),
        (irl(demos, new, "--env", "Hopper-v5"), "dims 4/1, but Hopper-v5 has 11/3"),
        (irl(demos, new, "--env", "NoSuchEnv-v0"), "unknown env id 'NoSuchEnv-v0'"),
        (irl(demos, new, "--reward-lr", "inf"), "argument --reward-lr: must be a finite number"),
        (irl(demos, new, "--horizon", "0"), "--horizon must be positive, got 0"),
        (irl(demos, new, "--horizon", "5000"), f"--horizon 5000 exceeds {ENV}'s limit 1000"),
        (
            irl(demos, new, "--auto-alpha", "--no-auto-alpha", "--gamma", "1"),
            "--gamma must be in [0, 1), got 1.0",
        ),
        (["sweep", "--seeds", "a,b"], "argument --seeds: expected comma-separated integers"),
        (["sweep", "--jobs", "-1"], "--jobs must be >= 0, got -1"),
        (
            [
                "sweep",
                "--backend",
                "ray",
                "--address",
                "127.0.0.1:1",
                "--envs",
                ENV,
                "--demos",
                str(demos),
                "--out",
                str(new),
            ],
            "no Ray cluster answers at 127.0.0.1:1",
        ),
        (
            [
                "demos",
                "--expert",
                str(folder / "expert" / "actor.pt"),
                "--out",
                "/proc/nope/demos.npz",
            ],
            "cannot write demos to /proc/nope",
        ),
        (
            ["report", str(folder / "run"), "--out", "/proc/nope"],
            "cannot write the report to /proc/nope",
        ),
        (
            ["report", str(folder / "run"), "--expert-return", "nan"],
            "argument --expert-return: must be a finite number",
        ),
        (
            ["train-expert", "--env", ENV, "--out", str(folder / "a-file")],
            "is a file, not a folder",
        ),
    ]


def test_bad_input_is_one_line_and_exit_code_2(folder):
    before = snapshot(folder / "run")
    todo = cases(folder)
    with ThreadPoolExecutor(6) as pool:  # every case pays the imports: run several at once
        results = list(pool.map(lambda case: run(case[0]), todo))
    for (argv, needle), (done, seconds) in zip(todo, results, strict=True):
        assert_one_error_line(done, needle)
        assert len(done.stderr.strip().splitlines()) == 1, (argv, done.stderr)
        assert done.stdout == "", (argv, done.stdout)
        assert seconds < 60, (argv, seconds)  # refused before any training
    assert not (folder / "new-run").exists()
    assert snapshot(folder / "run") == before


def test_corrupt_checkpoint_is_refused_and_nothing_overwritten(folder, tmp_path):
    run_dir = tmp_path / "run"
    shutil.copytree(folder / "run", run_dir)
    checkpoint = (run_dir / "checkpoint.pt").read_bytes()
    for corrupt in (b"garbage", checkpoint[: len(checkpoint) // 2]):
        (run_dir / "checkpoint.pt").write_bytes(corrupt)
        before = snapshot(run_dir)
        # --iterations 2 would update config.json's budget if the run could continue
        done, _ = run(irl(folder / "demos.npz", run_dir, "--iterations", "2"))
        assert_one_error_line(done, f"checkpoint {run_dir / 'checkpoint.pt'} is corrupt")
        assert snapshot(run_dir) == before


def test_critic_divergence_without_nan_stops_and_keeps_the_last_checkpoint(folder, tmp_path):
    run_dir = tmp_path / "run"
    shutil.copytree(folder / "run", run_dir)
    before = snapshot(run_dir)
    done, _ = run(irl(folder / "demos.npz", run_dir, "--iterations", "2"), "-c", DIVERGING)
    assert_one_error_line(
        done, "the critic diverged in iteration 2: mean |Q| = 1e+12 exceeds 10x its bound"
    )
    assert snapshot(run_dir)["checkpoint.pt"] == before["checkpoint.pt"]
    assert snapshot(run_dir)["metrics.csv"] == before["metrics.csv"]  # iteration 1 only
    stopped = json.loads((run_dir / "stopped.json").read_text())
    assert stopped["iterations_done"] == 1 and "critic diverged in iteration 2" in stopped["reason"]


def test_q_bound_never_stops_a_normal_run():
    hopper = IRLConfig()  # c = 10, gamma = 0.99, alpha = 0.2; Hopper: 3 actions in [-1, 1]
    bound = q_bound(hopper, 3, 1.0, hopper.alpha)
    gaussian_low = 0.5 * math.log(2 * math.pi * math.e) - 20.0
    assert bound == pytest.approx((10 + 0.2 * 3 * abs(gaussian_low)) / 0.01)  # about 2115
    eqb = IRLConfig(bootstrap="erb+eqb")
    assert q_bound(eqb, 3, 1.0, 0.2) == pytest.approx(bound + math.log(2) / 0.01)
    normal = {"expert_q": 26.5, "learner_q": -100.0}  # the stability study's largest is 26.5
    check_q_bound(normal, bound, "here")
    check_q_bound({"expert_q": float("nan"), "learner_q": 1e3}, bound, "here")  # no ERB rows
    with pytest.raises(UserError, match="diverged here"):
        check_q_bound(
            {"expert_q": float("nan"), "learner_q": -1.1 * Q_MARGIN * bound}, bound, "here"
        )


def test_python_api_raises_the_same_errors(folder):
    with pytest.raises(ConfigError, match="horizon"):
        IRLConfig(horizon=0)
    with pytest.raises(ValueError, match="shaky"):  # a ConfigError is a ValueError too
        ToyConfig(shaky=1.5)
    with pytest.raises(UserError, match="obs row 3 holds NaN"):
        load_demos(str(bad_demos(folder, "nan-api", nan_obs)), ENV, 1)
    with pytest.raises(UserError, match="use auto or HOST:PORT"):
        check_ray_address("no-port")
    start = time.time()
    with pytest.raises(UserError, match="no Ray cluster answers"):
        check_ray_address("127.0.0.1:1")
    assert time.time() - start < 5
