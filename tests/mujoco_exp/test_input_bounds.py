"""Every input checked where it enters, once (issue 34): one table of bounds for the command
lines and the Python API (integers, finite numbers, ranges), sizes refused before allocation,
demo metadata that follow their schema; each command line case in its own process."""

from __future__ import annotations

import json
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from mujoco_exp.config import IRLConfig
from mujoco_exp.demos import smoke_demos
from mujoco_exp.demos_file import FIELDS, check_demos
from tests.helpers.tiny_runs import ENV, TINY, assert_one_error_line, run
from toytree.bootstrapping import Bootstrapping
from toytree.config import ToyConfig
from toytree.errors import ConfigError, UserError


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Good demos, and copies whose metadata or flags are wrong."""
    root = tmp_path_factory.mktemp("input_bounds")
    smoke_demos(root, ENV, episodes=2)
    meta = json.loads((root / "demos.json").read_text())
    with np.load(root / "demos.npz") as f:
        data = {k: f[k].copy() for k in FIELDS}

    def variant(name: str, meta_text: str, **arrays: np.ndarray) -> None:
        np.savez(root / f"{name}.npz", **{**data, **arrays})
        (root / f"{name}.json").write_text(meta_text)

    variant("other-env", json.dumps({**meta, "env": "Hopper-v5"}))
    variant("list-meta", "[1, 2, 3]")
    variant("nan-return", json.dumps({**meta, "expert_det_return_mean": "NaN"}))
    variant("other-count", json.dumps({**meta, "transitions": meta["transitions"] + 1}))
    terminated = data["terminated"].astype(np.int64)
    terminated[0] = 7
    variant("terminated-7", json.dumps(meta), terminated=terminated)
    variant("float-flags", json.dumps(meta), has_next_action=data["has_next_action"].astype(float))
    return root


def irl(demos: str | Path, out: str | Path, *extra: str) -> list[str]:
    return ["irl", "--env", ENV, "--demos", str(demos), "--out", str(out), *TINY, *extra]


def test_values_out_of_bounds_are_one_line_before_any_training(folder):
    demos, new = folder / "demos.npz", folder / "new-run"
    cases = [
        (irl(demos, new, "--tau", "5"), "--tau must be in (0, 1], got 5.0"),
        (irl(demos, new, "--reward-clamp", "-1"), "--reward-clamp must be positive, got -1.0"),
        (
            irl(demos, new, "--reward-weight-decay", "-0.001"),
            "--reward-weight-decay must be >= 0, got -0.001",
        ),
        (irl(demos, new, "--seed", "-1"), "--seed must be in [0, 18446744073709551615], got -1"),
        (irl(demos, new, "--seed", str(2**64)), f"--seed must be in [0, {2**64 - 1}], got"),
        (
            irl(demos, new, "--random-steps", "40"),
            "--random-steps 40 covers the whole run (40 env steps): SAC would never update",
        ),
        (
            ["train-expert", "--env", ENV, "--steps", "500", "--out", str(new)],
            "--random-steps 10000 covers the whole run (500 env steps)",
        ),
        (
            irl(demos, new, "--replay-size", str(10**12)),
            "GiB of memory (replay buffer",
        ),
        (irl(demos, new, "--hidden", str(10**6)), "(actor and critics"),
        (
            irl(demos, new, "--learner-episodes", str(10**9)),
            "lower --horizon or --learner-episodes",
        ),
        (
            ["demo", "--iterations", "2.5", "--out", str(new)],
            "argument --iterations: invalid int value: '2.5'",
        ),
    ]
    with ThreadPoolExecutor(6) as pool:
        results = list(pool.map(lambda case: run(case[0]), cases))
    for (argv, needle), (done, seconds) in zip(cases, results, strict=True):
        assert_one_error_line(done, needle)
        assert len(done.stderr.strip().splitlines()) == 1, (argv, done.stderr)
        assert seconds < 60
    assert not new.exists()


def test_demo_metadata_and_flags_follow_the_schema(folder):
    new = folder / "new-run"
    cases = [
        ("other-env", "names the env Hopper-v5, not InvertedPendulum-v5"),
        ("list-meta", "list-meta.json is not a JSON object"),
        ("nan-return", "expert_det_return_mean must be a number, got 'NaN'"),
        ("other-count", "transitions, the demos hold"),
        ("terminated-7", "terminated is stored as int64, not bool"),
        ("float-flags", "has_next_action is stored as float64, not bool"),
    ]
    with ThreadPoolExecutor(6) as pool:
        results = list(pool.map(lambda c: run(irl(folder / f"{c[0]}.npz", new)), cases))
    for (_, needle), (done, _) in zip(cases, results, strict=True):
        assert_one_error_line(done, needle)
    assert not new.exists()


def test_report_of_a_run_whose_demos_metadata_is_a_list_asks_for_the_expert_return(
    folder, tmp_path
):
    done, _ = run(irl(folder / "demos.npz", tmp_path / "study" / "run"))
    assert done.returncode == 0, done.stderr
    (tmp_path / "study" / "run" / "demos.json").write_text("[1, 2]")
    shutil.copy(folder / "list-meta.json", folder / "demos-list.json")
    config = json.loads((tmp_path / "study" / "run" / "config.json").read_text())
    config["demos"] = str(folder / "demos-list.npz")  # its NAME.json is a list too
    (tmp_path / "study" / "run" / "config.json").write_text(json.dumps(config))
    done, _ = run(["report", str(tmp_path / "study"), "--out", str(tmp_path / "report")])
    assert_one_error_line(done, f"return for {ENV}: pass --expert-return")  # no TypeError


def test_a_sweep_checks_every_envs_demos_before_any_run(folder, tmp_path):
    envs = f"{ENV},InvertedDoublePendulum-v5"
    argv = ["sweep", "--envs", envs, "--demos", str(folder / "demos.npz"), "--seeds", "0"]
    done, seconds = run([*argv, "--out", str(tmp_path / "s"), *TINY])
    assert_one_error_line(done, "obs/action dims 4/1, but InvertedDoublePendulum-v5 has 9/1")
    assert seconds < 60 and not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: ToyConfig(iterations=10.0), "iterations must be an integer, got 10.0"),
        (lambda: ToyConfig(seeds=True), "seeds must be an integer, got True"),
        (
            lambda: ToyConfig(grid_policy_lrs=(1e-2, float("nan"))),
            "grid-policy-lrs must be a finite number, got nan",
        ),
        (lambda: ToyConfig(grid_branchings=(10, 1)), "grid-branchings must be >= 2, got 1"),
        (lambda: IRLConfig(iterations=10.0), "--iterations must be an integer, got 10.0"),
        (lambda: IRLConfig(tau=5.0), r"--tau must be in \(0, 1\], got 5.0"),
        (lambda: IRLConfig(reward_clamp=-1.0), "--reward-clamp must be positive"),
        (lambda: IRLConfig(hidden=True), "--hidden must be an integer, got True"),
    ],
)
def test_the_python_api_refuses_what_the_command_line_refuses(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


@pytest.mark.parametrize(
    ("changes", "reason"),
    [
        ({"expert_fraction": 1.5}, r"must be in \[0, 1\], got 1.5"),
        ({"expert_fraction": float("nan")}, "must be a finite number, got nan"),
        ({"alpha_expert": 0.0}, "must be positive, got 0.0"),
        ({"alpha_expert": float("inf")}, "must be a finite number, got inf"),
        ({"eqb_value": "max"}, "must be one of soft-max, .*, sac-plus-bonus, got 'max'"),
        ({"eqb_without_next_action": 1}, "must be true or false, got 1"),
    ],
)
def test_one_function_checks_every_learners_bootstrapping(changes, reason):
    """The toy, the IRL loop and ERBSAC refuse the same knobs with the same reason, each
    naming it as its own users spell it (toytree.bootstrapping.check_bootstrapping)."""
    from mujoco_exp.sb3 import ERBSAC

    (name,) = changes
    spellings = [
        (lambda: Bootstrapping(**changes), name),
        (lambda: ToyConfig(**changes), name.replace("_", "-")),
        (lambda: IRLConfig(**changes), "--" + name.replace("_", "-")),
    ]
    if name in ("expert_fraction", "alpha_expert"):  # ERBSAC's own knobs
        spellings.append((lambda: ERBSAC("MlpPolicy", ENV, expert={}, **changes), name))
    for make, spelled in spellings:
        with pytest.raises(ConfigError, match=f"^{spelled} {reason}$"):
            make()


def test_erbsac_refuses_nan_and_bad_demos_before_learning():
    from mujoco_exp.sb3 import ERBSAC

    with pytest.raises(ValueError, match="alpha_expert must be a finite number, got nan"):
        ERBSAC("MlpPolicy", ENV, expert={}, alpha_expert=float("nan"))
    low, high = np.full(1, -3.0), np.full(1, 3.0)
    with pytest.raises(UserError, match="lack the field actions, rewards, next_obs, next_actions"):
        check_demos({"obs": np.zeros((2, 4))}, "given as a dict", ENV, 4, low, high)
