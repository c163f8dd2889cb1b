"""Reward quality without training: correlations of r(s) with the task's reward."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from mujoco_exp.config import ExpertConfig
from mujoco_exp.demos import smoke_demos
from mujoco_exp.expert import train_expert
from mujoco_exp.reward_quality import (
    SOURCES,
    build_state_set,
    correlations,
    load_state_set,
    quality_table,
)
from toytree.errors import UserError

ENV = "InvertedPendulum-v5"


class Linear(torch.nn.Module):
    def __init__(self, weights):
        super().__init__()
        self.w = torch.tensor(weights, dtype=torch.float32)

    def forward(self, obs):
        return obs @ self.w


def states_paying(reward_of) -> dict:
    obs = np.random.default_rng(0).normal(size=(30, 2)).astype(np.float32)
    return {"obs": obs, "reward": reward_of(obs), "source": np.repeat([0, 1, 2], 10)}


def test_correlations_by_hand():
    states = states_paying(lambda o: 2 * o[:, 0] + 1)  # the task pays a rising function of s_0
    same = correlations(Linear([1.0, 0.0]), states)
    assert list(same) == [*SOURCES, "all"]
    assert all(p == pytest.approx(1) and s == pytest.approx(1) for p, s in same.values())
    opposite = correlations(Linear([-3.0, 0.0]), states)
    assert all(p == pytest.approx(-1) and s == pytest.approx(-1) for p, s in opposite.values())
    # a monotone but not linear reward: Spearman sees the ranking, Pearson less than 1
    cubed = correlations(Linear([1.0, 0.0]), states_paying(lambda o: o[:, 0] ** 3))
    assert cubed["all"][1] == pytest.approx(1) and cubed["all"][0] < 0.99
    constant = correlations(Linear([0.0, 0.0]), states)
    assert all(np.isnan(p) and np.isnan(s) for p, s in constant.values())


def test_state_set_and_table_end_to_end(tmp_path):
    demos = smoke_demos(tmp_path / "expert", ENV, episodes=2)
    actor = (
        train_expert(
            ExpertConfig(
                env=ENV,
                steps=100,
                eval_every=100,
                random_steps=50,
                hidden=16,
                batch_size=16,
                eval_episodes=1,
                out=str(tmp_path / "middling"),
            )
        ).path
        / "actor.pt"
    )
    counts = build_state_set(ENV, demos, str(actor), tmp_path / "states.npz", episodes=1)
    states = load_state_set(tmp_path / "states.npz")
    assert np.bincount(states["source"]).tolist() == [counts[s] for s in SOURCES]
    # the expert's states are its demos' next states, with the reward paid on arriving there
    # (InvertedPendulum-v5: 1, or 0 on the step that falls)
    with np.load(demos) as d:
        np.testing.assert_array_equal(states["obs"][states["source"] == 0], d["next_obs"])
        np.testing.assert_array_equal(states["reward"][states["source"] == 0], d["rewards"])
        assert states["reward"][states["source"] == 0].tolist() == (1.0 - d["terminated"]).tolist()
    info = json.loads((tmp_path / "states.json").read_text())
    assert (info["env"], info["counts"]) == (ENV, counts)
    with pytest.raises(UserError, match="no reward snapshots"):
        quality_table([str(tmp_path)], str(tmp_path / "states.npz"))
    (tmp_path / "bad.npz").write_bytes(b"not npz")
    with pytest.raises(UserError, match="missing or corrupt"):
        load_state_set(tmp_path / "bad.npz")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mujoco_exp",
            "reward-states",
            "--env",
            "Hopper-v5",
            "--demos",
            demos,
            "--middling-actor",
            str(actor),
            "--out",
            str(tmp_path / "h.npz"),
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert out.stderr.strip().splitlines()[-1].startswith("mujoco_exp: error: ")
