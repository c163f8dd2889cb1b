"""``sweep``: the same tiny grid on the local and the Ray backend gives the same run folders."""

import csv
from pathlib import Path

import pytest

from mujoco_exp.config import IRLConfig
from mujoco_exp.demos import smoke_demos
from mujoco_exp.sweep import make_tasks, parse_methods, sweep
from toytree.errors import UserError

ENV = "InvertedPendulum-v5"


def metrics(root: Path) -> dict[str, list[dict]]:
    out = {}
    for path in sorted(root.rglob("metrics.csv")):
        with open(path, newline="") as f:
            out[str(path.relative_to(root))] = [
                {k: v for k, v in r.items() if not k.endswith("_s")} for r in csv.DictReader(f)
            ]
    return out


def test_local_and_ray_backends_run_the_same_runs(tmp_path):
    demos = smoke_demos(tmp_path, ENV, episodes=1)
    base = IRLConfig(
        expert_episodes=1,
        iterations=1,
        sac_steps=40,
        random_steps=20,
        batch_size=16,
        hidden=16,
        learner_episodes=1,
        horizon=10,
        eval_episodes=1,
    )
    methods = parse_methods("maxentirl:none,maxentirl:erb+eqb")
    for backend in ("local", "ray"):
        tasks = make_tasks(base, [ENV], methods, [0], demos, str(tmp_path / backend))
        assert sweep(tasks, backend, jobs=2) == []
    local, ray = metrics(tmp_path / "local"), metrics(tmp_path / "ray")
    assert sorted(local) == [
        f"{ENV}-maxentirl/erb+eqb/seed0/metrics.csv",
        f"{ENV}-maxentirl/none/seed0/metrics.csv",
    ]
    assert local == ray and all(len(rows) == 1 for rows in local.values())
    with pytest.raises(UserError, match="unknown backend"):
        sweep(tasks, "slurm")
