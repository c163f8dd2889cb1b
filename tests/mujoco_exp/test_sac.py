"""SAC and EQB targets in mujoco_exp against hand-computed numbers; shared recipes; truncation."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch

import mujoco_exp.irl
import mujoco_exp.sac
import toytree.recipes
from mujoco_exp.buffer import ReplayBuffer
from mujoco_exp.config import SACConfig
from mujoco_exp.sac import SAC
from mujoco_exp.sac_agent import Learner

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
    sac = SAC(1, 1, 1.0, SACConfig(hidden=2, gamma=GAMMA, alpha=ALPHA))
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
    return {
        "obs": torch.zeros(n, 1),
        "act": torch.zeros(n, 1),
        "rew": torch.ones(n),
        "next_obs": torch.zeros(n, 1),
        "done": torch.tensor(done),
        "use_eqb": torch.tensor(use_eqb),
        "next_act_expert": torch.tensor(next_act_expert).reshape(n, 1),
    }


def test_sac_and_eqb_targets_by_hand(hand_sac):
    # rows: EQB (a'_E = 0.5), EQB terminated, learner, learner terminated
    b = batch([0.0, 1.0, 0.0, 1.0], [True, True, False, False], [0.5, 0.5, 0.0, 0.0])
    t = hand_sac.critic_target(b)
    np.testing.assert_allclose(t.q_pi_targ.numpy(), [2.0] * 4, rtol=1e-6)
    np.testing.assert_allclose(t.q_expert_targ.numpy(), [3.0, 3.0, 2.0, 2.0], rtol=1e-6)
    # y_E = 1 + 0.99 * log(e^3 + e^2) = 1 + 0.99 * 3.3132617 (Eq. 4, 6 at alpha_E = 1)
    # y   = 1 + 0.99 * (2 - 0.2 * 19.0810615) = -0.7980501 (Eq. 1)
    np.testing.assert_allclose(t.backup.numpy(), [4.2801291, 1.0, -0.7980501, 1.0], atol=2e-6)
    assert abs(LOGP - 19.0810615) < 1e-6


def test_eqb_rows_found_by_mask_not_position(hand_sac):
    """An expert row without a'_E (a terminated expert episode) in the middle of the expert
    block must not shift the EQB rows after it: row 2's a'_E = 1 gives Q_m = 4, so
    y_E = 1 + 0.99 log(e^4 + e^2) = 1 + 0.99 * 4.1269280 = 5.0856587."""
    b = batch([0.0, 0.0, 0.0, 0.0], [True, False, True, False], [0.5, 0.0, 1.0, 0.0])
    t = hand_sac.critic_target(b)
    np.testing.assert_allclose(t.q_expert_targ.numpy(), [3.0, 2.0, 4.0, 2.0], rtol=1e-6)
    np.testing.assert_allclose(
        t.backup.numpy(), [4.2801291, -0.7980501, 5.0856587, -0.7980501], atol=2e-6
    )


# V on an EQB row with Q_m(s', a'_E) = 3, Q_m(s', a~') = 2, alpha_E = 1, alpha = 0.2,
# log pi(a~'|s') = 19.0810615: y_E = 1 + 0.99 V.
VARIANT_VALUES = {
    "soft-max": 3.3132617,  # log(e^3 + e^2)
    "soft-max-minus-log2": 3.3132617 - 0.6931472,
    "hard-max": 3.0,
    "sac-plus-bonus": 2.0 - 0.2 * 19.0810615 + 0.6931472,  # no a'_E at all
    "policy-entropy-kept": 3.0080648,  # log(e^3 + e^(2 - 0.2 * 19.0810615))
}


@pytest.mark.parametrize("variant", sorted(VARIANT_VALUES))
def test_eqb_value_variants_by_hand(hand_sac, variant):
    hand_sac.recipe = dataclasses.replace(hand_sac.recipe, eqb_value=variant)
    t = hand_sac.critic_target(batch([0.0, 0.0], [True, False], [0.5, 0.0]))
    expected = [1 + GAMMA * VARIANT_VALUES[variant], -0.7980501]
    np.testing.assert_allclose(t.backup.numpy(), expected, atol=3e-6)


def test_actor_log_prob_matches_its_samples():
    actor = SAC(3, 2, 2.0, SACConfig(hidden=8)).actor
    obs = torch.randn(5, 3)
    with torch.no_grad():
        a, logp = actor(obs)
        np.testing.assert_allclose(actor.log_prob(obs, a).numpy(), logp.numpy(), atol=2e-3)


def test_eqb_diagnostics_by_hand(hand_sac):
    b = batch([0.0, 0.0], [True, False], [0.5, 0.0])
    b["is_expert"] = torch.tensor([True, False])
    q = hand_sac.critic(b["obs"], b["act"]).detach()[:, 0]  # Q_1, Q_2 on the expert row
    stats = dict(zip(mujoco_exp.sac.ROW_STATS, hand_sac.update(b).stats.tolist(), strict=True))
    # expert weight 1 - w = sigmoid((Q_E - Q_pi) / alpha_E) = sigmoid(1); gap Q_E - Q_pi = 1;
    # bonus V_EQB - max = log(1 + e^-1) = 0.3132617
    assert stats["eqb_rows"] == stats["expert_rows"] == stats["learner_rows"] == 1
    assert stats["eqb_expert_weight"] == pytest.approx(0.7310586, abs=1e-6)
    assert stats["eqb_q_gap"] == pytest.approx(1.0, abs=1e-6)
    assert stats["eqb_bonus"] == pytest.approx(0.3132617, abs=1e-6)
    assert stats["expert_target"] == pytest.approx(4.2801291, abs=2e-6)
    assert stats["learner_target"] == pytest.approx(-0.7980501, abs=2e-6)
    assert stats["learner_logp_next"] == pytest.approx(LOGP, abs=1e-4)
    # Q and the squared TD error are the critics' mean, before the step
    assert stats["expert_q"] == pytest.approx(float(q.mean()), abs=1e-6)
    assert stats["expert_td2"] == pytest.approx(float(((q - 4.2801291) ** 2).mean()), rel=1e-5)


def test_update_moves_critic_towards_target(hand_sac):
    b = batch([0.0, 0.0], [False, False], [0.0, 0.0])
    before = hand_sac.critic(b["obs"], b["act"]).detach()
    y = hand_sac.critic_target(b).backup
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
