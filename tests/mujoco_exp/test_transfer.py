"""Reward transfer: a fresh SAC trained on a frozen reward snapshot, on InvertedPendulum-v5."""

import csv
import shutil
import subprocess
import sys

import pytest
import torch

from mujoco_exp.config import TransferConfig
from mujoco_exp.demos import smoke_demos
from mujoco_exp.irl import run_irl
from mujoco_exp.transfer import run_transfer, transfer_results, transfer_table
from tests.helpers.tiny_runs import ENV, tiny
from toytree.errors import UserError


@pytest.fixture(scope="module")
def snapshot(tmp_path_factory):
    root = tmp_path_factory.mktemp("irl")
    demos = smoke_demos(root / "expert", ENV, episodes=2)
    run = run_irl(tiny(demos, root / "irl", iterations=2, bootstrap="erb+eqb"), progress=False)
    return run.path / "reward" / "iter0002.pt"


def small(out, **kw) -> TransferConfig:
    base = dict(
        env=ENV,
        steps=200,
        eval_every=100,
        random_steps=50,
        hidden=32,
        batch_size=32,
        eval_episodes=1,
        out=str(out),
    )
    return TransferConfig(**{**base, **kw})


def curve(run) -> list[dict]:
    with open(run.path / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_transfer_trains_on_the_snapshot_and_evaluates_the_true_reward(snapshot, tmp_path):
    learned = run_transfer(small(tmp_path / "learned", reward=str(snapshot)))
    control = run_transfer(small(tmp_path / "control"))
    a, b = curve(learned), curve(control)
    assert [r["step"] for r in a] == ["100", "200"]
    # Same seed and the same random phase: the runs part only once the updates start, where
    # the critic sees r(s) instead of the task's reward.
    assert a[0]["loss_q"] != b[0]["loss_q"]
    assert (learned.path / "reward.pt").read_bytes() == snapshot.read_bytes()
    results = transfer_results(tmp_path)
    assert [r.source for r in results] == ["true reward", "maxentirl/erb+eqb s0 @ 2"]
    assert all(r.finished for r in results)
    assert results[1].final == float(a[-1]["det_return_mean"])
    table = transfer_table(results, expert_return=1000.0)
    assert table[2].startswith("| true reward | 0 | 200 |")
    assert results[1].method == "maxentirl/erb+eqb"
    assert (results[1].source_seed, results[1].source_iteration) == (0, 2)


def test_a_finished_transfer_committed_without_checkpoint_is_kept(snapshot, tmp_path):
    run = run_transfer(small(tmp_path / "r", reward=str(snapshot)))
    run.checkpoint.unlink()
    for name in ("actor.pt", "actor_best.pt"):
        (run.path / name).unlink()  # committed without its actors
    before = (run.path / "metrics.csv").read_bytes()
    run_transfer(small(tmp_path / "r", reward=str(snapshot)))
    assert (run.path / "metrics.csv").read_bytes() == before
    with pytest.raises(UserError, match="cannot be resumed"):
        run_transfer(small(tmp_path / "r", reward=str(snapshot), steps=300))


def test_transfer_refuses_another_snapshot_env_or_a_corrupt_file(snapshot, tmp_path):
    other = tmp_path / "other.pt"
    shutil.copy(snapshot, other)
    run_transfer(small(tmp_path / "r", reward=str(other), steps=100))
    state = torch.load(other, weights_only=True)
    state["state_dict"] = {k: v + 1 for k, v in state["state_dict"].items()}
    torch.save(state, other)  # the same path now holds another reward
    with pytest.raises(UserError, match="trained on another reward"):
        run_transfer(small(tmp_path / "r", reward=str(other), steps=200))
    with pytest.raises(UserError, match="learned on InvertedPendulum-v5, not on Hopper-v5"):
        run_transfer(small(tmp_path / "h", env="Hopper-v5", reward=str(snapshot)))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mujoco_exp",
            "transfer",
            "--env",
            ENV,
            "--reward",
            str(tmp_path / "missing.pt"),
            "--out",
            str(tmp_path / "m"),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        f"mujoco_exp: error: reward snapshot {tmp_path / 'missing.pt'} does not exist"
    ]


def test_report_prints_the_transfer_table(snapshot, tmp_path):
    run_transfer(small(tmp_path / "runs" / "learned" / "seed0", reward=str(snapshot)))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mujoco_exp",
            "report",
            str(tmp_path / "runs"),
            "--out",
            str(tmp_path / "report"),
            "--expert-return",
            "500",
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert "| maxentirl/erb+eqb s0 @ 2 | 0 | 200 |" in out.stdout
    assert (tmp_path / "report" / "transfer.md").read_text().strip() == out.stdout.strip()


def test_headline_gains_a_transfer_column_and_the_control(snapshot, tmp_path):
    from mujoco_exp.headline import headline
    from mujoco_exp.results import expert_return

    run_transfer(small(tmp_path / "learned" / "seed0", reward=str(snapshot)))
    run_transfer(small(tmp_path / "true" / "seed0"))
    irl_root = snapshot.parent.parent
    text = headline([str(irl_root), str(tmp_path)])
    row = next(line for line in text.splitlines() if "MaxEntIRL + ERB + EQB" in line)
    (result,) = [r for r in transfer_results(tmp_path) if r.method]
    expert = expert_return(irl_root / "demos.json")  # the level of every share
    assert row.endswith(f" @2: {result.final / expert:.0%} (s0 {result.final / expert:.0%}) |")
    assert "transfer control (a fresh SAC on the true reward, 200 steps)" in text
