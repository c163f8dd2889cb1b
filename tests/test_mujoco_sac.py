"""SAC and EQB targets in mujoco_exp against hand-computed numbers; shared recipes; truncation."""

import gymnasium as gym
import numpy as np
import pytest
import torch

import mujoco_exp.irl
import mujoco_exp.sac
import toytree.recipes
from mujoco_exp.buffer import ReplayBuffer
from mujoco_exp.config import SACConfig
from mujoco_exp.learner import Learner
from mujoco_exp.sac import SAC

GAMMA, ALPHA = 0.99, 0.2
# log pi(a~'|s') of the actor below: N(0, e^-20) density at its mean, tanh Jacobian 1 at 0.
LOGP = 20.0 - 0.5 * np.log(2 * np.pi)


def test_recipes_are_the_toytree_functions():
    assert mujoco_exp.sac.bootstrapped_target is toytree.recipes.bootstrapped_target
    assert mujoco_exp.sac.eqb_mixing_weight is toytree.recipes.eqb_mixing_weight
    assert mujoco_exp.irl.erb_batch is toytree.recipes.erb_batch


@pytest.fixture
def hand_sac(monkeypatch):
    """SAC on 1-d states and actions whose target critics compute Q_1 = 2 + 2 relu(a) and
    Q_2 = 3 + 2 relu(a) (so Q_m = Q_1), and whose actor samples a~' = 0 with no noise."""
    monkeypatch.setattr(torch, "randn_like", torch.zeros_like)
    sac = SAC(1, 1, 1.0, SACConfig(hidden=2, gamma=GAMMA, alpha=ALPHA), alpha_expert=1.0)
    with torch.no_grad():
        for p in [*sac.critic_targ.parameters(), *sac.actor.parameters()]:
            p.zero_()
        w, b = sac.critic_targ.weights, sac.critic_targ.biases
        w[0][:, 1, 0] = 1.0  # unit 0 of layer 1 reads the action
        w[1][:, 0, 0] = 1.0
        w[2][:, 0, 0] = 2.0
        b[2][0], b[2][1] = 2.0, 3.0
        sac.actor.log_std.bias.fill_(-20.0)
    return sac


def batch(done, use_eqb, next_act_expert):
    n = len(done)
    return {"obs": torch.zeros(n, 1), "act": torch.zeros(n, 1), "rew": torch.ones(n),
            "next_obs": torch.zeros(n, 1), "done": torch.tensor(done),
            "use_eqb": torch.tensor(use_eqb),
            "next_act_expert": torch.tensor(next_act_expert).reshape(n, 1)}


def test_sac_and_eqb_targets_by_hand(hand_sac):
    # rows: EQB (a'_E = 0.5), EQB terminated, learner, learner terminated
    b = batch([0.0, 1.0, 0.0, 1.0], [True, True, False, False], [0.5, 0.5, 0.0, 0.0])
    y, q_pi, q_e, n_eqb = hand_sac.critic_target(b)
    assert n_eqb == 2
    np.testing.assert_allclose(q_pi.numpy(), [2.0] * 4, rtol=1e-6)
    np.testing.assert_allclose(q_e[:2].numpy(), [3.0, 3.0], rtol=1e-6)
    # y_E = 1 + 0.99 * log(e^3 + e^2) = 1 + 0.99 * 3.3132617 (Eq. 4, 6 at alpha_E = 1)
    # y   = 1 + 0.99 * (2 - 0.2 * 19.0810615) = -0.7980501 (Eq. 1)
    np.testing.assert_allclose(y.numpy(), [4.2801291, 1.0, -0.7980501, 1.0], atol=2e-6)
    assert abs(LOGP - 19.0810615) < 1e-6


def test_eqb_diagnostics_by_hand(hand_sac):
    info = hand_sac.update(batch([0.0, 0.0], [True, False], [0.5, 0.0]))
    # expert weight 1 - w = sigmoid((Q_E - Q_pi) / alpha_E) = sigmoid(1); gap Q_E - Q_pi = 1
    assert float(info.eqb_weight) == pytest.approx(0.7310586, abs=1e-6)
    assert float(info.eqb_gap) == pytest.approx(1.0, abs=1e-6)


def test_update_moves_critic_towards_target(hand_sac):
    b = batch([0.0, 0.0], [False, False], [0.0, 0.0])
    before = hand_sac.critic(b["obs"], b["act"]).detach()
    y = hand_sac.critic_target(b)[0]
    for _ in range(20):
        hand_sac.update(b)
    after = hand_sac.critic(b["obs"], b["act"]).detach()
    assert (after - y).abs().max() < (before - y).abs().max()


def test_truncation_bootstraps_termination_does_not():
    learner = Learner(SACConfig(env="InvertedPendulum-v5", random_steps=10_000, hidden=8))
    learner.env = gym.make("InvertedPendulum-v5", max_episode_steps=5)
    learner.run(300, learner.uniform_batch)
    d = {k: v[: learner.buffer.size] for k, v in learner.buffer.data.items()}
    fell = np.abs(d["next_obs"][:, 1]) > 0.2  # InvertedPendulum terminates past 0.2 rad
    np.testing.assert_array_equal(d["done"], fell.astype(np.float32))
    episode_end = np.ones(len(fell), bool)
    episode_end[:-1] = (d["next_obs"][:-1] != d["obs"][1:]).any(1)
    truncated = episode_end & ~fell
    assert truncated.sum() >= 5 and fell.sum() >= 1  # both kinds of episode end occurred
    assert (d["done"][truncated] == 0).all()


def test_buffer_compact_state_round_trip():
    buf = ReplayBuffer(2, 1, 10)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=2)
    for t in range(13):  # wraps around once; an episode break at t = 6
        nxt = rng.normal(size=2)
        buf.store(obs, rng.normal(size=1), float(t), nxt, t == 6)
        obs = rng.normal(size=2) if t == 6 else nxt
    state = buf.state_dict(keep=7)
    assert len(state["break_rows"]) == 2  # the break and the newest row
    other = ReplayBuffer(2, 1, 10)
    other.load_state_dict(state)
    idx = buf.chronological(7)
    for k in buf.data:
        np.testing.assert_array_equal(other.data[k][:7], buf.data[k][idx])
