"""ERB and EQB recipes (toytree/recipes.py): hand-computed numbers, invariants, numpy == torch."""

import math

import numpy as np
import pytest
import torch
from hypothesis import example, given
from hypothesis import strategies as st

from toytree import recipes
from toytree.bootstrapping import Bootstrapping
from toytree.config import METHODS, ToyConfig
from toytree.errors import ConfigError

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
alphas = st.floats(min_value=1e-3, max_value=10.0)


def test_soft_value_hand_computed():
    # 2 - 0.2 * (-1.5) = 2.3: a likely action (log pi near 0) earns little entropy bonus
    assert recipes.soft_value(2.0, -1.5, 0.2) == pytest.approx(2.3)
    assert recipes.soft_value(2.0, 0.0, 0.2) == 2.0


def test_sac_target_hand_computed():
    # y = 1 + 0.5 * (1 - 0) * (2 - 0.2 * (-1.5)) = 1 + 0.5 * 2.3
    assert recipes.sac_target(1.0, 0.0, 2.0, -1.5, gamma=0.5, alpha=0.2) == pytest.approx(2.15)
    # termination stops bootstrapping: y = r
    assert recipes.sac_target(1.0, 1.0, 2.0, -1.5, gamma=0.5, alpha=0.2) == 1.0


def test_eqb_value_hand_computed():
    # alpha log(e^{0} + e^{0}) = log 2 at alpha = 1
    assert recipes.eqb_value(0.0, 0.0, 1.0) == pytest.approx(math.log(2.0))
    # alpha = 0.5: 0.5 log(e^{2} + e^{4})
    assert recipes.eqb_value(1.0, 2.0, 0.5) == pytest.approx(0.5 * math.log(math.e**2 + math.e**4))


def test_eqb_value_no_overflow_at_large_q():
    q = np.array([1e6, -1e6, 1e6])
    v = recipes.eqb_value(q, np.array([1e6, -1e6, -1e6]), 1.0)
    np.testing.assert_allclose(v, [1e6 + math.log(2), -1e6 + math.log(2), 1e6], rtol=0, atol=1e-6)
    vt = recipes.eqb_value(torch.tensor([1e6], dtype=torch.float64), torch.tensor([1e6 - 1.0]), 1.0)
    assert vt.item() == pytest.approx(1e6 + math.log(1 + math.exp(-1.0)), abs=1e-6)


def test_eqb_value_rejects_non_positive_alpha():
    with pytest.raises(ValueError, match="alpha"):
        recipes.eqb_value(0.0, 0.0, 0.0)


@given(q_e=finite, q_pi=finite, alpha=alphas)
def test_eqb_value_is_a_soft_max(q_e, q_pi, alpha):
    v = recipes.eqb_value(np.float64(q_e), np.float64(q_pi), alpha)
    hi = max(q_e, q_pi)
    assert hi - 1e-9 * max(1.0, abs(hi)) <= v <= hi + alpha * math.log(2) + 1e-9 * max(1.0, abs(hi))


@given(q_e=st.floats(-20, 20), q_pi=st.floats(-20, 20), alpha=st.floats(0.05, 5.0))
@example(q_e=1.0, q_pi=-14.0, alpha=1.125)  # optimum w* = 1.6e-6, next to the boundary
def test_eqb_closed_form_matches_brute_force_over_w(q_e, q_pi, alpha):
    """Appendix: V_EQB = max_w [w (Q(a~') - alpha log w) + (1 - w) (Q(a'_E) - alpha log(1 - w))]."""
    # A linear grid for interior optima plus a logit grid for optima within 1e-5 of 0 or 1
    # (e.g. Q gap 15 at alpha 1: w* = 1.6e-6, which the linear grid's 5e-6 step misses).
    w = np.sort(
        np.concatenate(
            [np.linspace(1e-9, 1 - 1e-9, 200001), 1 / (1 + np.exp(-np.linspace(-40, 40, 200001)))]
        )
    )
    w = w[(w > 0) & (w < 1)]
    objective = w * (q_pi - alpha * np.log(w)) + (1 - w) * (q_e - alpha * np.log1p(-w))
    best = objective.max()
    v = recipes.eqb_value(np.float64(q_e), np.float64(q_pi), alpha)
    assert v == pytest.approx(best, abs=1e-6 * max(1.0, alpha))
    w_star = recipes.eqb_mixing_weight(np.float64(q_e), np.float64(q_pi), alpha)
    i = np.argmax(objective)
    assert w_star == pytest.approx(w[i], abs=2e-5 + 1e-5 / alpha)


@given(q_e=st.floats(-50, 50), q_pi=st.floats(-50, 50), logp=st.floats(-20, 20))
def test_policy_entropy_kept_lies_between_sac_value_and_its_soft_max(q_e, q_pi, logp):
    """Only the policy's entropy term kept: at least max(Q(a'_E), SAC's value Q(a~') - alpha log
    pi) and at most that plus alpha_E log 2, and SAC's value itself once a'_E is far worse."""
    v = recipes.expert_row_value("policy-entropy-kept", q_e, q_pi, logp, 0.2, 1.0)
    sac_value = q_pi - 0.2 * logp
    assert max(q_e, sac_value) - 1e-9 <= v <= max(q_e, sac_value) + math.log(2) + 1e-9
    far = recipes.expert_row_value("policy-entropy-kept", sac_value - 60.0, q_pi, logp, 0.2, 1.0)
    assert far == pytest.approx(sac_value, abs=1e-12)


def test_eqb_value_with_entropy_hand_computed():
    # exponents: (1 - 1*(-1)) / 1 = 2 and (0 - 1*(-2)) / 1 = 2 -> log(2 e^2) = 2 + log 2
    v = recipes.eqb_value_with_entropy(1.0, -1.0, 0.0, -2.0, 1.0)
    assert v == pytest.approx(2.0 + math.log(2.0))


def test_mixing_weight_hand_computed():
    # w = 1 / (1 + e^{(Q_E - Q_pi) / alpha}) = 1 / (1 + e^{1})
    assert recipes.eqb_mixing_weight(2.0, 1.0, 1.0) == pytest.approx(1 / (1 + math.e))
    assert recipes.eqb_mixing_weight(np.float64(1e6), np.float64(-1e6), 1.0) == 0.0


def test_eqb_target_hand_computed():
    assert recipes.eqb_target(0.5, 0.0, 3.0, gamma=0.9) == pytest.approx(0.5 + 2.7)
    assert recipes.eqb_target(0.5, 1.0, 3.0, gamma=0.9) == 0.5


def test_bootstrapped_target_switches_per_transition_numpy_and_torch():
    args = dict(gamma=1.0, alpha=0.2, alpha_expert=1.0)
    r, d = np.array([0.0, 0.0]), np.array([0.0, 0.0])
    q_pi, logp, q_e = np.array([1.0, 1.0]), np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    mask = np.array([True, False])
    y = recipes.bootstrapped_target(r, d, q_pi, logp, q_e, mask, **args)
    np.testing.assert_allclose(y, [1.0 + math.log(2.0), 1.2])
    yt = recipes.bootstrapped_target(
        *(torch.tensor(a) for a in (r, d, q_pi, logp, q_e, mask)), **args
    )
    np.testing.assert_allclose(yt.numpy(), y)


@given(size=st.integers(1, 512), fraction=st.floats(0.0, 1.0))
def test_erb_split_keeps_total_and_fraction(size, fraction):
    n_expert, n_learner = recipes.erb_split(size, fraction)
    assert n_expert + n_learner == size
    assert abs(n_expert - fraction * size) <= 0.5


@pytest.mark.parametrize("bad", [-0.1, 1.5])
def test_erb_split_rejects_fraction_out_of_range(bad):
    with pytest.raises(ValueError, match="expert fraction"):
        recipes.erb_split(10, bad)


def test_erb_batch_composition_numpy():
    expert = {"obs": np.full((5, 2), 7.0), "next_action": np.ones((5, 1))}
    learner = {"obs": np.zeros((100, 2))}
    batch = recipes.erb_batch(expert, learner, 10, 0.3, np.random.default_rng(0), learner_size=4)
    assert batch["is_expert"].tolist() == [True] * 3 + [False] * 7
    assert (batch["obs"][:3] == 7.0).all() and (batch["obs"][3:] == 0.0).all()
    assert batch["next_action"][:3].tolist() == [[1.0]] * 3
    assert batch["next_action"][3:].tolist() == [[0.0]] * 7


def test_erb_batch_torch_and_ring_buffer_bound():
    expert = {"obs": torch.arange(5.0)}
    learner = {"obs": torch.arange(100.0, 200.0)}
    batch = recipes.erb_batch(expert, learner, 64, 0.5, np.random.default_rng(1), learner_size=3)
    assert batch["is_expert"].dtype == torch.bool and int(batch["is_expert"].sum()) == 32
    assert set(batch["obs"][32:].tolist()) <= {100.0, 101.0, 102.0}
    assert set(batch["obs"][:32].tolist()) <= set(range(5))


def test_erb_batch_pure_learner_and_pure_expert():
    expert, learner = {"x": np.ones(3)}, {"x": np.zeros(3)}
    rng = np.random.default_rng(2)
    assert recipes.erb_batch(expert, learner, 8, 0.0, rng)["x"].sum() == 0
    assert recipes.erb_batch(expert, learner, 8, 1.0, rng)["x"].sum() == 8
    with pytest.raises(ValueError, match="empty"):
        recipes.erb_batch(expert, {"x": np.zeros(0)}, 8, 0.5, rng)


def test_sqil_reward_linear_schedule_and_first_rows_by_hand():
    from toytree.recipes import first_rows, linear_schedule, sqil_reward

    assert sqil_reward(np.array([True, False, True])).tolist() == [1.0, 0.0, 1.0]
    assert [linear_schedule(0.5, 0.1, i, 4) for i in range(6)] == pytest.approx(
        [0.5, 0.4, 0.3, 0.2, 0.1, 0.1]
    )
    assert linear_schedule(0.5, 0.1, 3, 0) == 0.5  # over = 0: constant
    mask = np.array([True, False, True, True, True, False])
    assert first_rows(mask, 0.5).tolist() == [True, False, True, False, False, False]
    assert first_rows(mask, 0.0).tolist() == [False] * 6
    assert first_rows(mask, 1.0).tolist() == mask.tolist()


def test_each_toy_method_is_one_bootstrapping():
    """``ToyConfig.recipe``: the batch share and EQB each method's lanes get, from one
    description (``toytree.bootstrapping``) with the MuJoCo loop's and ERBSAC's."""
    config = ToyConfig(expert_fraction=0.25, alpha_expert=0.5, eqb_value="hard-max")
    shares = {m: config.recipe(m).batch_fraction for m in METHODS}
    assert shares == {"maxentirl": 0.0, "erb": 0.25, "erb+eqb": 0.25, "bc": 1.0}
    assert [m for m in METHODS if config.recipe(m).eqb] == ["erb+eqb"]
    assert config.recipe("erb+eqb") == Bootstrapping("erb+eqb", 0.25, 0.5, "hard-max")
    with pytest.raises(ConfigError, match="unknown method 'sqil'"):
        config.recipe("sqil")  # the toy has no SQIL
    with pytest.raises(ConfigError, match="^bootstrap must be one of none, erb, erb.eqb, sqil"):
        Bootstrapping("bc")
