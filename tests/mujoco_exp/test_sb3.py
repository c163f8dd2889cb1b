"""ERB and EQB on Stable-Baselines3 (``mujoco_exp.sb3.ERBSAC``), and demos as Minari datasets
(``mujoco_exp.minari_io``): targets equal to our SAC's, exact expert shares, save/load, smoke
runs, the Minari round trip and its bad input."""

from __future__ import annotations

import dataclasses
import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch

from mujoco_exp.cli import main
from mujoco_exp.config import IRLConfig, SACConfig
from mujoco_exp.demos import read_demos, smoke_demos
from mujoco_exp.demos_file import FIELDS
from mujoco_exp.sac import SAC
from mujoco_exp.sb3 import ERBSAC
from toytree.bootstrapping import Bootstrapping
from toytree.config import ToyConfig

ENV = "InvertedPendulum-v5"  # 4 observations, actions in [-3, 3]
HIDDEN = 16


@pytest.fixture(scope="module")
def demos(tmp_path_factory) -> str:
    return smoke_demos(tmp_path_factory.mktemp("sb3"), ENV, episodes=3)


def make_model(demos, **kw) -> ERBSAC:
    settings = dict(
        expert=demos,
        ent_coef=0.2,
        batch_size=64,
        learning_starts=50,
        policy_kwargs=dict(net_arch=[HIDDEN, HIDDEN]),
        seed=0,
        device="cpu",
    )
    return ERBSAC("MlpPolicy", ENV, **{**settings, **kw})


def copy_weights(model: ERBSAC, sac: SAC) -> None:
    """SB3's actor and target critics into ours (same layers; TwinQ stacks W^T per critic)."""
    actor = model.actor
    with torch.no_grad():
        for ours, theirs in ((0, 0), (2, 2)):
            sac.actor.body[ours].weight.copy_(actor.latent_pi[theirs].weight)
            sac.actor.body[ours].bias.copy_(actor.latent_pi[theirs].bias)
        sac.actor.mu.load_state_dict(actor.mu.state_dict())
        sac.actor.log_std.load_state_dict(actor.log_std.state_dict())
        nets = model.critic_target.q_networks
        for i, layer in enumerate((0, 2, 4)):
            sac.critic_targ.weights[i].copy_(torch.stack([q[layer].weight.T for q in nets]))
            sac.critic_targ.biases[i].copy_(torch.stack([q[layer].bias[None] for q in nets]))


@pytest.mark.parametrize("eqb", [True, False])
def test_critic_target_equals_our_sac(demos, eqb):
    model = make_model(demos, eqb=eqb, learning_starts=10**6)
    model.learn(120)  # fills the replay buffer, no update
    # Ours with act_limit 1: SB3's critics see actions scaled to [-1, 1].
    sac = SAC(4, 1, 1.0, SACConfig(hidden=HIDDEN, alpha=0.2, device="cpu"))
    with torch.no_grad():  # SB3 adds 1e-6 in log(1 - tanh(u)^2): keep tanh off saturation
        model.actor.mu.weight.mul_(0.1)
        model.actor.log_std.weight.mul_(0.1)
        model.actor.log_std.bias.fill_(-1.5)
    copy_weights(model, sac)
    batch = model.sample_batch(64)
    assert int(batch.use_eqb.sum()) > 0 if eqb else int(batch.use_eqb.sum()) == 0
    data = batch.data
    ours_batch = {
        "next_obs": data.next_observations.float(),
        "rew": data.rewards.squeeze(1),
        "done": data.dones.squeeze(1),
        "use_eqb": batch.use_eqb,
        "next_act_expert": batch.next_expert_actions,
    }
    torch.manual_seed(1)  # the same noise for both actors' a~' ~ pi(.|s')
    ours = sac.critic_target(ours_batch).backup
    torch.manual_seed(1)
    theirs = model.td_target(batch, model.ent_coef_tensor).squeeze(1)
    torch.testing.assert_close(theirs, ours, rtol=1e-6, atol=1e-5)


def test_expert_share_is_exact(demos):
    model = make_model(demos, learning_starts=10**6)
    model.learn(80)
    expert = read_demos(demos)
    for fraction, n_expert in ((0.25, 16), (0.0, 0), (0.5, 32), (1.0, 64)):
        model.recipe = dataclasses.replace(model.recipe, expert_fraction=fraction)
        batch = model.sample_batch(64)
        assert int(batch.is_expert.sum()) == n_expert
        assert batch.is_expert[:n_expert].all() and len(batch.data.observations) == 64
        # Expert rows are demo rows (rewards included), actions scaled to [-1, 1].
        obs = batch.data.observations[:n_expert].float().numpy()
        match = (obs[:, None] == expert["obs"][None]).all(-1)
        assert match.any(1).all()
        i = match.argmax(1)
        np.testing.assert_allclose(batch.data.rewards[:n_expert, 0], expert["rewards"][i])
        np.testing.assert_allclose(
            batch.data.actions[:n_expert, 0], expert["actions"][i, 0] / 3, rtol=1e-6
        )
        has_next = torch.as_tensor(expert["has_next_action"][i])
        assert torch.equal(batch.use_eqb[:n_expert], has_next)


def test_default_expert_fraction_is_the_papers(demos):
    """Half of every batch is expert rows unless told otherwise, as in the paper (Algorithm 1)
    and in the toy's and the IRL loop's defaults."""
    model = make_model(demos, learning_starts=10**6)
    model.learn(80)
    assert model.recipe == Bootstrapping("erb+eqb", expert_fraction=0.5, alpha_expert=1.0)
    assert (
        model.recipe.expert_fraction == IRLConfig().expert_fraction == ToyConfig().expert_fraction
    )
    assert int(model.sample_batch(64).is_expert.sum()) == 32
    assert not ERBSAC("MlpPolicy", ENV, expert=demos, eqb=False, device="cpu").recipe.eqb


def test_save_load_round_trip(demos, tmp_path):
    model = make_model(demos, expert_fraction=0.5, alpha_expert=0.5)
    model.learn(100)
    model.save(tmp_path / "model.zip")
    loaded = ERBSAC.load(tmp_path / "model.zip", env=model.get_env(), device="cpu")
    obs = np.random.default_rng(0).normal(size=(8, 4)).astype(np.float32)
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    assert loaded.recipe == Bootstrapping("erb+eqb", 0.5, 0.5)
    for name in ("recipe", "ent_coef", "gamma", "batch_size"):
        assert getattr(loaded, name) == getattr(model, name), name
    for key, values in model.expert_rows.data.items():
        np.testing.assert_array_equal(loaded.expert_rows.data[key], values)
    loaded.learn(60, reset_num_timesteps=False)  # trains on with the saved rows
    loaded.set_expert(read_demos(demos))  # or with others


@pytest.mark.parametrize("eqb", [True, False])
def test_learn_smoke(demos, eqb):
    model = make_model(demos, eqb=eqb, ent_coef="auto")
    model.learn(300)
    assert model._n_updates == 250
    assert np.isfinite(model.logger.name_to_value["train/critic_loss"])


def test_bad_settings(demos):
    with pytest.raises(ValueError, match="expert_fraction"):
        make_model(demos, expert_fraction=1.5)
    with pytest.raises(ValueError, match="needs expert transitions"):
        make_model(None)
    with pytest.raises(ValueError, match="n_steps=1"):
        make_model(demos, n_steps=3)


def test_minari_round_trip(demos, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    assert main(["demos", "--from-demos", demos, "--export-minari", "test/pendulum-v0"]) == 0
    from mujoco_exp.minari_io import minari_metadata, read_minari

    ours = read_demos(demos)
    theirs, meta = read_minari("test/pendulum-v0")
    assert set(theirs) == set(FIELDS)
    for key in ("obs", "actions", "rewards", "next_obs", "terminated", "truncated", "episode"):
        np.testing.assert_array_equal(theirs[key], ours[key], err_msg=key)
        assert theirs[key].dtype == ours[key].dtype
    np.testing.assert_array_equal(theirs["has_next_action"], ours["has_next_action"])
    has = ours["has_next_action"]
    np.testing.assert_array_equal(theirs["next_actions"][has], ours["next_actions"][has])
    assert meta == minari_metadata("test/pendulum-v0")
    assert meta == json.loads(Path(demos).with_suffix(".json").read_text())
    import minari

    dataset = minari.load_dataset("test/pendulum-v0")
    stored = dataset.storage.metadata
    assert stored["ref_max_score"] == meta["expert_det_return_mean"]
    assert dataset.env_spec.id == ENV
    # irl reads it by name.
    out = tmp_path / "run"
    argv = ["irl", "--env", ENV, "--demos", "minari:test/pendulum-v0", "--out", str(out)]
    tiny = ["--expert-episodes", "1", "--iterations", "1", "--sac-steps", "30"]
    tiny += ["--random-steps", "20", "--batch-size", "16", "--hidden", "16"]
    tiny += ["--learner-episodes", "1", "--horizon", "10", "--eval-episodes", "1"]
    assert main(argv + tiny) == 0
    assert (out / "demos.json").is_file()
    capsys.readouterr()
    # A taken name is refused before anything is recorded.
    assert main(["demos", "--from-demos", demos, "--export-minari", "test/pendulum-v0"]) == 2
    assert "exists already" in capsys.readouterr().err


def test_minari_keeps_the_last_next_action_of_a_truncated_episode(demos, tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    from mujoco_exp.minari_io import export_minari, read_minari

    data = read_demos(demos)
    last = np.flatnonzero(data["episode"] == 0)[-1]  # episode 0 made to end by the time limit
    data["terminated"][last], data["truncated"][last] = False, True
    data["has_next_action"][last], data["next_actions"][last] = True, 1.25
    path = tmp_path / "truncated.npz"
    np.savez(path, **data)
    shutil.copy(Path(demos).with_suffix(".json"), path.with_suffix(".json"))
    export_minari(str(path), "test/truncated-v0")
    back, _ = read_minari("test/truncated-v0")
    for key in FIELDS:
        np.testing.assert_array_equal(back[key], data[key], err_msg=key)


def test_minari_dataset_made_elsewhere(tmp_path, monkeypatch):
    """Without our infos the last step of every episode has no a'_E."""
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    import minari
    from minari.data_collector import EpisodeBuffer

    from mujoco_exp.minari_io import read_minari

    rng = np.random.default_rng(0)
    obs = rng.normal(size=(6, 4)).astype(np.float32)
    actions = rng.uniform(-3, 3, size=(5, 1)).astype(np.float32)
    episode = EpisodeBuffer(
        observations=obs,
        actions=actions,
        rewards=np.ones(5),
        terminations=np.zeros(5, bool),
        truncations=np.array([0, 0, 0, 0, 1], bool),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Minari's unset-author warnings
        minari.create_dataset_from_buffers("test/elsewhere-v0", [episode], env=ENV)
    data, meta = read_minari("test/elsewhere-v0")
    assert data["has_next_action"].tolist() == [True] * 4 + [False]
    np.testing.assert_array_equal(data["next_actions"][:4], actions[1:])
    np.testing.assert_array_equal(data["next_obs"], obs[1:])
    assert data["truncated"].tolist() == [False] * 4 + [True]
    assert meta["env"] == ENV


def test_minari_bad_input(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    argv = ["irl", "--env", ENV, "--demos", "minari:nope", "--out", str(tmp_path / "r")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no Minari dataset 'nope'" in err, err
    assert not (tmp_path / "r").exists()
    assert main(["demos", "--from-demos", "x.npz", "--export-minari", "noversion"]) == 2
    assert "a Minari id is (namespace/)name-vN" in capsys.readouterr().err
