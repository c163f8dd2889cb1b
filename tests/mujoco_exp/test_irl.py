"""IRL loop on InvertedPendulum-v5 with tiny budgets: every objective x bootstrap end to end,
ERB batch composition, reward relabelling, demos schema, resume after interruptions."""

import csv
import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

import mujoco_exp.demos
from mujoco_exp.config import OBJECTIVES, DemosConfig, ExpertConfig, IRLConfig
from mujoco_exp.demos import record_demos, smoke_demos
from mujoco_exp.demos_file import FIELDS
from mujoco_exp.envs import evaluate, make_env
from mujoco_exp.expert import load_actor_file, train_expert
from mujoco_exp.irl import IRLRun, run_irl
from tests.helpers.tiny_runs import ENV, tiny
from toytree.errors import UserError

TIMING = {"sac_s", "iteration_s"}


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    return smoke_demos(tmp_path_factory.mktemp("expert"), ENV, episodes=4)


def rows(run_dir) -> list[dict]:
    with open(Path(run_dir) / "metrics.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]


@pytest.mark.parametrize("objective", OBJECTIVES)
@pytest.mark.parametrize("bootstrap", ["none", "erb", "erb+eqb"])
def test_end_to_end(demos, tmp_path, objective, bootstrap):
    run = run_irl(
        tiny(demos, tmp_path / "run", objective=objective, bootstrap=bootstrap), progress=False
    )
    (row,) = rows(run.path)
    assert int(row["env_steps"]) == 120
    assert np.isfinite(float(row["det_return_mean"])) and float(row["det_return_mean"]) >= 1
    assert np.isfinite(float(row["disc_loss"])) == (objective != "maxentirl")
    assert np.isfinite(float(row["eqb_expert_weight"])) == (bootstrap == "erb+eqb")
    if bootstrap == "erb+eqb":
        assert 0.0 < float(row["eqb_expert_weight"]) < 1.0


def test_firl_objectives_train_the_discriminator_disc_net_names(demos, tmp_path):
    """f-IRL's ResNetAIRLDisc by default; ``--disc-net relu``, the older one, on request; a
    MaxEntIRL run trains none."""
    from mujoco_exp.objectives import Discriminator, ReluDiscriminator

    made = {
        name: IRLRun(tiny(demos, tmp_path / name, objective=objective, **kw)).disc
        for name, objective, kw in [
            ("default", "js", {}),
            ("relu", "js", {"disc_net": "relu"}),
            ("ant", "fkl", {"disc_blocks": 5}),
            ("maxentirl", "maxentirl", {}),
        ]
    }
    assert type(made["default"]) is Discriminator and len(made["default"].blocks) == 2
    assert type(made["relu"]) is ReluDiscriminator and len(made["ant"].blocks) == 5
    assert made["maxentirl"] is None


@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.5, 1.0])
def test_erb_batch_has_exact_expert_fraction_and_relabelled_rewards(demos, tmp_path, fraction):
    irl = IRLRun(
        tiny(demos, tmp_path, bootstrap="erb+eqb", expert_fraction=fraction, batch_size=100)
    )
    irl.learner.run(80, irl.learner.uniform_batch)  # random steps only: fills the buffer
    with torch.no_grad():
        irl.reward.net[-1].bias.fill_(0.37)  # a reward unlike the stored true ones
    batch = irl.sac_batch()
    n_expert = round(100 * fraction)
    expert_obs = {tuple(o) for o in irl.expert["obs"]}
    from_expert = np.array([tuple(o) in expert_obs for o in batch["obs"].numpy()])
    assert from_expert[:n_expert].all() and not from_expert[n_expert:].any()
    # EQB on exactly the expert rows that have a next expert action (all but terminations)
    expected = np.arange(100) < n_expert
    expected[:n_expert] &= batch["done"][:n_expert].numpy() == 0
    np.testing.assert_array_equal(batch["use_eqb"].numpy(), expected)
    with torch.no_grad():
        np.testing.assert_allclose(batch["rew"].numpy(), irl.reward(batch["obs"]).numpy())
    assert not np.allclose(batch["rew"].numpy(), 1.0)  # the stored true reward is 1 per step


def test_demos_schema(demos, monkeypatch, tmp_path):
    with np.load(demos) as f:
        d = {k: f[k] for k in f.files}
    assert set(d) == set(FIELDS)
    same_episode = d["episode"][1:] == d["episode"][:-1]
    np.testing.assert_array_equal(
        d["next_actions"][:-1][same_episode], d["actions"][1:][same_episode]
    )
    np.testing.assert_array_equal(d["next_obs"][:-1][same_episode], d["obs"][1:][same_episode])
    np.testing.assert_array_equal(d["has_next_action"], ~d["terminated"])
    # With a 5-step time limit episodes truncate: the expert's action at s' is recorded.
    monkeypatch.setattr(
        mujoco_exp.demos, "make_env", lambda env_id: gym.make(env_id, max_episode_steps=5)
    )
    actor_path = str(Path(demos).parent / "expert" / "actor.pt")
    record_demos(
        DemosConfig(expert=actor_path, episodes=3, eval_episodes=1, out=str(tmp_path / "t.npz"))
    )
    with np.load(tmp_path / "t.npz") as f:
        t = {k: f[k] for k in f.files}
    _, actor = load_actor_file(actor_path)
    rows_truncated = np.flatnonzero(t["truncated"])
    assert len(rows_truncated) >= 1 and t["has_next_action"][rows_truncated].all()
    for i in rows_truncated:
        np.testing.assert_allclose(t["next_actions"][i], actor(t["next_obs"][i], None))


def test_resume_after_interruption_mid_iteration(demos, tmp_path, monkeypatch):
    config = tiny(demos, tmp_path / "a", iterations=3, bootstrap="erb+eqb")
    reference = rows(run_irl(config, progress=False).path)
    interrupted = dataclasses.replace(config, out=str(tmp_path / "b"))
    calls = {"n": 0}
    original = IRLRun.update_reward

    def update_then_die(self, trajs):
        calls["n"] += 1
        if calls["n"] == 2:  # during iteration 2, after its SAC phase
            raise KeyboardInterrupt
        return original(self, trajs)

    monkeypatch.setattr(IRLRun, "update_reward", update_then_die)
    with pytest.raises(KeyboardInterrupt):
        run_irl(interrupted, progress=False)
    assert len(rows(tmp_path / "b")) == 1
    monkeypatch.setattr(IRLRun, "update_reward", original)
    assert rows(run_irl(interrupted, progress=False).path) == reference
    # the iteration budget may grow: the run continues where it stopped
    longer = rows(run_irl(dataclasses.replace(interrupted, iterations=4), progress=False).path)
    assert longer[:3] == reference and len(longer) == 4


def test_kill_9_then_same_command_resumes(demos, tmp_path):
    out = tmp_path / "k"
    args = [
        sys.executable,
        "-m",
        "mujoco_exp",
        "irl",
        "--env",
        ENV,
        "--demos",
        demos,
        "--expert-episodes",
        "2",
        "--iterations",
        "3",
        "--sac-steps",
        "300",
        "--random-steps",
        "60",
        "--batch-size",
        "32",
        "--hidden",
        "32",
        "--learner-episodes",
        "2",
        "--horizon",
        "30",
        "--eval-episodes",
        "1",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not (out / "checkpoint.pt").exists():
        time.sleep(0.05)
    time.sleep(0.3)  # inside iteration 2
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(rows(out))
    assert done_before < 3
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    reference = run_irl(tiny(demos, tmp_path / "ref", iterations=3, sac_steps=300), progress=False)
    assert rows(out) == rows(reference.path)


def test_each_iteration_leaves_the_actor_it_evaluated(demos, tmp_path):
    """actor.pt, evaluated as the run evaluates, gives its last row's returns exactly; a
    resumed folder that lost it gets it back from the checkpoint."""
    config = tiny(demos, tmp_path / "r", iterations=2)
    run_irl(config, progress=False)
    last = rows(tmp_path / "r")[-1]
    saved, actor = load_actor_file(str(tmp_path / "r" / "actor.pt"))
    assert saved["env"] == ENV and saved["total_steps"] == int(last["env_steps"])
    ev = evaluate(make_env(ENV), actor, config.seed, config.eval_episodes, index=1)
    assert ev["det_return_mean"] == float(last["det_return_mean"])
    assert ev["stoch_return_mean"] == float(last["stoch_return_mean"])
    written = (tmp_path / "r" / "actor.pt").read_bytes()
    (tmp_path / "r" / "actor.pt").unlink()
    run_irl(config, progress=False)
    assert (tmp_path / "r" / "actor.pt").read_bytes() == written


def test_irl_never_restarts_a_run_committed_without_its_checkpoint(demos, tmp_path):
    """A finished run is committed without checkpoint.pt: the same command leaves its curve as
    it is, and a longer budget is refused rather than started over from iteration 0."""
    config = tiny(demos, tmp_path / "r", iterations=2)
    run_irl(config, progress=False)
    (tmp_path / "r" / "checkpoint.pt").unlink()
    curve = (tmp_path / "r" / "metrics.csv").read_text()
    run_irl(config, progress=False)
    assert (tmp_path / "r" / "metrics.csv").read_text() == curve
    with pytest.raises(UserError, match="holds 2 iterations but no checkpoint.pt"):
        run_irl(dataclasses.replace(config, iterations=3), progress=False)
    assert (tmp_path / "r" / "metrics.csv").read_text() == curve


def tiny_expert(out: Path, **kw) -> ExpertConfig:
    """An InvertedPendulum expert run of a few hundred steps, 1 evaluation episode each."""
    base = dict(env=ENV, random_steps=100, hidden=16, eval_episodes=1, out=str(out))
    return ExpertConfig(**{**base, **kw})


def test_train_expert_keeps_the_best_evaluated_actor(tmp_path):
    """actor_best.pt is the actor of the best deterministic evaluation, actor.pt the latest."""
    out = tmp_path / "expert"
    train_expert(tiny_expert(out, steps=300, eval_every=100))
    with open(out / "metrics.csv") as f:
        curve = list(csv.DictReader(f))
    best_row = max(curve, key=lambda row: float(row["det_return_mean"]))
    best = torch.load(out / "actor_best.pt", weights_only=False)
    latest = torch.load(out / "actor.pt", weights_only=False)
    assert best["total_steps"] == int(best_row["step"])
    assert latest["total_steps"] == 300


def test_train_expert_stops_at_its_target_return(tmp_path):
    """--stop-at-return ends the run after the first evaluation that reaches it (every
    InvertedPendulum episode returns at least 1); lifting it continues the same run."""
    config = tiny_expert(tmp_path / "e", steps=1000, eval_every=100, stop_at_return=1.0)
    train_expert(config)
    assert len((tmp_path / "e" / "metrics.csv").read_text().splitlines()) == 1 + 1
    assert torch.load(tmp_path / "e" / "actor.pt", weights_only=False)["total_steps"] == 100
    train_expert(dataclasses.replace(config, steps=200, stop_at_return=0.0))
    assert len((tmp_path / "e" / "metrics.csv").read_text().splitlines()) == 1 + 2
    assert torch.load(tmp_path / "e" / "actor.pt", weights_only=False)["total_steps"] == 200


def test_train_expert_never_restarts_a_shipped_expert(tmp_path):
    """A folder with actor.pt but no checkpoint (a shipped expert) is finished or refused."""
    config = tiny_expert(tmp_path / "e", steps=150, eval_every=150)
    train_expert(config)
    (tmp_path / "e" / "checkpoint.pt").unlink()
    curve = (tmp_path / "e" / "metrics.csv").read_text()
    train_expert(config)  # finished: returns without touching anything
    assert (tmp_path / "e" / "metrics.csv").read_text() == curve
    with pytest.raises(UserError, match="cannot be resumed"):
        train_expert(dataclasses.replace(config, steps=300))
    assert (tmp_path / "e" / "metrics.csv").read_text() == curve


def test_eqb_without_next_action_equals_erb_bit_for_bit(demos, tmp_path):
    """The plumbing identity of the EQB study: EQB with no a'_E anywhere is ERB."""
    erb = run_irl(tiny(demos, tmp_path / "erb", bootstrap="erb", iterations=2), progress=False)
    ident = run_irl(
        tiny(
            demos, tmp_path / "id", bootstrap="erb+eqb", iterations=2, eqb_without_next_action=True
        ),
        progress=False,
    )
    assert rows(erb.path) == rows(ident.path)
    eqb = run_irl(tiny(demos, tmp_path / "eqb", bootstrap="erb+eqb", iterations=2), progress=False)
    assert rows(eqb.path) != rows(erb.path)


@pytest.mark.parametrize(
    "variant",
    ["soft-max-minus-log2", "hard-max", "entropy-kept", "policy-entropy-kept", "sac-plus-bonus"],
)
def test_eqb_variants_run_and_log_their_bonus(demos, tmp_path, variant):
    run = run_irl(tiny(demos, tmp_path, bootstrap="erb+eqb", eqb_value=variant), progress=False)
    (row,) = rows(run.path)
    bonus = float(row["eqb_bonus"])
    if variant == "hard-max":
        assert bonus == 0.0
    elif variant == "soft-max-minus-log2":  # log(1 + e^-|gap|) - log 2 lies in [-log 2, 0]
        assert -np.log(2) <= bonus <= 0.0
    else:
        assert np.isfinite(bonus)


def test_diagnostics_per_row_group(demos, tmp_path):
    (none,) = rows(run_irl(tiny(demos, tmp_path / "n"), progress=False).path)
    (erb,) = rows(run_irl(tiny(demos, tmp_path / "e", bootstrap="erb"), progress=False).path)
    for name in ("td2", "q", "target", "logp_next"):
        assert np.isnan(float(none[f"expert_{name}"])) and np.isfinite(float(erb[f"expert_{name}"]))
        assert np.isfinite(float(none[f"learner_{name}"]))
    assert float(none["learner_td2"]) >= 0
    assert float(erb["reward_expert_mean"]) == float(none["reward_expert_mean"])  # same init


def test_frozen_reward_never_moves(demos, tmp_path):
    run = run_irl(
        tiny(demos, tmp_path, bootstrap="erb+eqb", iterations=2, freeze_reward=True), progress=False
    )
    first, second = rows(run.path)
    assert first["reward_expert_mean"] == second["reward_expert_mean"]


def test_reward_net_layer_structures():
    from torch import nn

    from mujoco_exp.nets import RewardNet

    firl = [type(m) for m in RewardNet(11, 64, 10.0).net]
    assert firl == [nn.Linear, nn.Linear, nn.ReLU, nn.Linear]  # f-IRL's MLPReward [64, 64]
    mlp = [type(m) for m in RewardNet(11, 64, 10.0, "mlp").net]
    assert mlp == [nn.Linear, nn.ReLU, nn.Linear, nn.ReLU, nn.Linear]
    net = RewardNet(3, 4, 0.5)
    with torch.no_grad():
        net.net[-1].bias.fill_(7.0)
    assert float(net(torch.zeros(1, 3)).detach().max()) == 0.5  # clamped to [-c, c]


@pytest.mark.parametrize(
    "bad",
    [
        dict(bootstrap="eqb"),
        dict(objective="gail"),
        dict(eqb_value="max"),
        dict(reward_net="cnn"),
        dict(expert_fraction=1.5),
        dict(reward_lr=float("inf")),
        dict(lr=float("nan")),
        dict(horizon=0),
    ],
)
def test_configs_are_validated_when_built(bad):
    with pytest.raises(ValueError):
        IRLConfig(demos="d.npz", out="o", **bad)


def test_ant_observes_what_firl_observed():
    """Ant-v5 without its contact forces: the 27 entries f-IRL's Ant-v2 runs could see
    (qpos without x and y, then qvel); other tasks keep gymnasium's default."""
    from mujoco_exp.envs import make_env

    ant = make_env("Ant-v5")
    obs, _ = ant.reset(seed=0)
    data = ant.unwrapped.data
    assert obs.shape == (27,)
    np.testing.assert_allclose(obs, np.concatenate([data.qpos[2:], data.qvel]), rtol=1e-6)
    assert make_env("Hopper-v5").observation_space.shape == (11,)


def test_reward_snapshots_follow_their_schedule_and_reload_exactly(demos, tmp_path):
    from mujoco_exp.snapshots import load_snapshot, snapshot_path

    config = tiny(demos, tmp_path / "r", iterations=3, reward_snapshot_every=2)
    run = run_irl(config, progress=False)
    saved = sorted(p.name for p in (run.path / "reward").iterdir())
    assert saved == ["iter0000.pt", "iter0002.pt", "iter0003.pt"]  # init, every 2nd, last
    live = IRLRun(config)
    live.load_state_dict(torch.load(run.checkpoint, weights_only=False)["irl"])
    net, meta = load_snapshot(snapshot_path(run.path, 3), env=ENV)
    states = torch.as_tensor(np.random.default_rng(0).normal(size=(500, 4)), dtype=torch.float32)
    with torch.no_grad():
        assert torch.equal(net(states), live.reward(states))
        # The initialisation differs from the learned net: the snapshots are not one net saved
        # three times.
        first, _ = load_snapshot(snapshot_path(run.path, 0))
        assert not torch.equal(first(states), net(states))
    assert (meta["iteration"], meta["bootstrap"], meta["seed"]) == (3, "none", 0)
    with pytest.raises(UserError, match="learned on InvertedPendulum-v5, not on Hopper-v5"):
        load_snapshot(snapshot_path(run.path, 3), env="Hopper-v5")
    (tmp_path / "bad.pt").write_bytes(b"not a snapshot")
    with pytest.raises(UserError, match="is corrupt"):
        load_snapshot(tmp_path / "bad.pt")


def test_sqil_pays_one_on_expert_rows_and_never_learns_a_reward(demos, tmp_path):
    config = tiny(demos, tmp_path / "s", bootstrap="sqil", iterations=2, batch_size=20)
    irl = IRLRun(config)
    irl.learner.run(config.random_steps, irl.sac_batch)  # fill the buffer (no updates yet)
    batch = irl.sac_batch()
    assert batch["rew"].tolist() == [1.0] * 10 + [0.0] * 10
    assert "use_eqb" not in batch
    run = run_irl(config, progress=False)
    first, second = rows(run.path)
    assert first["reward_expert_mean"] == second["reward_expert_mean"]
    assert not (run.path / "reward").exists()  # no snapshots of a reward that is never used
    with pytest.raises(ValueError, match="SQIL learns no reward"):
        tiny(demos, tmp_path / "x", bootstrap="sqil", objective="js")


def test_second_round_variants_set_their_batch_fields(demos, tmp_path):
    config = tiny(
        demos,
        tmp_path / "v",
        bootstrap="erb+eqb",
        batch_size=20,
        eqb_anneal=4,
        actor_rows="learner",
        actor_alpha_expert=True,
        expert_fraction=0.5,
        expert_fraction_final=0.1,
        expert_fraction_decay=4,
    )
    irl = IRLRun(config)
    irl.learner.run(config.random_steps, irl.sac_batch)
    irl.expert["has_next_action"] = np.ones_like(irl.expert["has_next_action"])  # no episode ends
    irl.iteration = 2  # half-way through both schedules
    batch = irl.sac_batch()
    n_expert = int(batch["is_expert"].sum())
    assert n_expert == 6  # 0.5 -> 0.1 over 4 iterations: 0.3 after 2, of 20 rows
    assert int(batch["use_eqb"].sum()) == 3  # half of the 6 expert rows keep V_EQB
    assert batch["actor_rows"].tolist() == [False] * 6 + [True] * 14
    assert batch["actor_alpha"].tolist() == pytest.approx([1.0] * 6 + [0.2] * 14)
    irl.iteration = 4  # the schedules' ends: no EQB rows, the final fraction
    batch = irl.sac_batch()
    assert (int(batch["is_expert"].sum()), int(batch["use_eqb"].sum())) == (2, 0)
    run_irl(dataclasses.replace(config, iterations=1), progress=False)  # trains end to end
    with pytest.raises(ValueError, match="need --bootstrap erb\\+eqb"):
        tiny(demos, tmp_path / "x", bootstrap="erb", eqb_anneal=3)
    with pytest.raises(ValueError, match="go together"):
        tiny(demos, tmp_path / "x", bootstrap="erb", expert_fraction_final=0.1)


def test_actor_variants_with_neutral_values_change_nothing(demos, tmp_path):
    """An actor mask that keeps every row and a per-row alpha equal to SAC's give SAC's update
    bit for bit: the variants' plumbing adds nothing of its own."""
    import copy

    config = tiny(demos, tmp_path / "n", bootstrap="erb", batch_size=20)
    irl = IRLRun(config)
    irl.learner.run(config.random_steps, irl.sac_batch)
    batch = irl.sac_batch()
    neutral = {
        **batch,
        "actor_rows": torch.ones(20, dtype=torch.bool),
        "actor_alpha": irl.learner.sac.log_alpha.detach().exp().expand(20),
    }
    a, b = irl.learner.sac, copy.deepcopy(irl.learner.sac)
    torch.manual_seed(5)
    a.update(batch)
    torch.manual_seed(5)
    b.update(neutral)
    for p, q in zip(a.actor.parameters(), b.actor.parameters(), strict=True):
        assert torch.equal(p, q)


def test_method_names_of_sqil_and_the_second_round_variants(demos, tmp_path):
    from mujoco_exp.results import method_name

    def name(**kw) -> str:
        config = tiny(demos, tmp_path, **kw)
        return method_name({"kind": "irl", **dataclasses.asdict(config)})

    assert name(bootstrap="sqil") == "sqil"
    assert name(bootstrap="erb", actor_rows="learner") == "maxentirl/erb [actor on learner rows]"
    assert name(bootstrap="erb+eqb", eqb_anneal=20) == "maxentirl/erb+eqb [EQB annealed over 20]"
    assert name(bootstrap="erb+eqb", actor_alpha_expert=True) == "maxentirl/erb+eqb [actor alpha_E]"
    decayed = name(bootstrap="erb+eqb", expert_fraction_final=0.05, expert_fraction_decay=20)
    assert decayed == "maxentirl/erb+eqb [fraction to 0.05 over 20]"
