"""Section 6's updates: hand-computed numbers, autograd checks, EQB, soft value iteration."""

import math

import numpy as np
import pytest
import torch

from toytree import ToyConfig, TreeMDP, path_reward, recipes, soft_value_iteration, updates
from toytree.autograd_loop import loop_sac_update
from toytree.learner import LaneLearner

LOG2 = math.log(2.0)


def test_policy_gradient_by_hand():
    # pi = (1/3, 2/3), Q = (1, 0), alpha = 1: J = (1 + log 3)/3 + (2/3) log 1.5
    logits = np.array([0.0, LOG2])
    q = np.array([1.0, 0.0])
    j = (1 + math.log(3)) / 3 + (2 / 3) * math.log(1.5)
    expected_0 = (1 / 3) * (1 + math.log(3) - j)
    assert updates.policy_objective(logits, q, 1.0) == pytest.approx(j, abs=1e-15)
    assert updates.policy_gradient(logits, q, 1.0) == pytest.approx(
        [expected_0, -expected_0], abs=1e-15
    )
    assert expected_0 == pytest.approx(0.3762549, abs=1e-7)


@pytest.mark.parametrize("alpha", [1.0, 0.2, 3.0])
def test_policy_gradient_matches_autograd(alpha):
    rng = np.random.default_rng(1)
    logits, q = rng.normal(size=(7, 5)) * 2, rng.normal(size=(7, 5)) * 4
    v = torch.tensor(logits, requires_grad=True)
    logp = torch.log_softmax(v, dim=1)
    (logp.exp() * (torch.tensor(q) - alpha * logp)).sum().backward()
    assert updates.policy_gradient(logits, q, alpha) == pytest.approx(v.grad.numpy(), abs=1e-12)
    assert updates.policy_gradient(logits, q, alpha).sum(axis=1) == pytest.approx(0, abs=1e-12)


def test_bc_gradient_matches_autograd():
    logits = np.array([[0.3, -1.0, 2.0]])
    v = torch.tensor(logits, requires_grad=True)
    torch.log_softmax(v, dim=1)[0, 0].backward()
    pi = updates.softmax_parts(logits)[0]
    assert updates.bc_gradient(pi, 0) == pytest.approx(v.grad.numpy(), abs=1e-15)


def target(
    done=0.0, q_sampled=2.0, q_expert=None, logp_expert=None, eqb=False, eqb_value="soft-max"
):
    """One transition's critic target with r = 0.5, pi(a~'|s') = 1/4, gamma = alpha = 1."""
    return updates.critic_targets(
        np.array([0.5]), np.array([done]), np.array([q_sampled]), np.log([0.25]),
        None if q_expert is None else np.array([q_expert]),
        None if logp_expert is None else np.log([logp_expert]),
        np.array([True]) if eqb else None, 1.0, 1.0, 1.0, eqb_value,
    )[0]  # fmt: skip


def test_sac_and_eqb_targets_by_hand():
    # Q(s', a~') = 2; EQB also sees Q(s', a'_E) = 3
    assert target() == pytest.approx(0.5 + 2 + math.log(4), abs=1e-15)
    assert target(q_expert=3.0, eqb=True) == pytest.approx(
        0.5 + math.log(math.e**3 + math.e**2), abs=1e-14
    )
    assert 0.5 + math.log(math.e**3 + math.e**2) == pytest.approx(3.8132617, abs=1e-7)
    # the kept-entropy form adds -log pi inside each exponent (appendix), pi(a'_E|s') = 1/2
    kept = target(q_expert=3.0, logp_expert=0.5, eqb=True, eqb_value="entropy-kept")
    assert kept == pytest.approx(0.5 + math.log(math.e**3 * 2 + math.e**2 * 4), abs=1e-14)
    # the study's ablations (recipes.expert_row_value)
    assert target(q_expert=3.0, eqb=True, eqb_value="soft-max-minus-log2") == pytest.approx(
        0.5 + math.log(math.e**3 + math.e**2) - math.log(2), abs=1e-14
    )
    assert target(q_expert=3.0, eqb=True, eqb_value="hard-max") == 3.5
    assert target(q_expert=3.0, eqb=True, eqb_value="sac-plus-bonus") == pytest.approx(
        0.5 + 2 + math.log(4) + math.log(2), abs=1e-14
    )
    # the soft maximum over Q(s', a'_E) and SAC's own value Q(s', a~') - log pi(a~'|s')
    assert target(q_expert=3.0, eqb=True, eqb_value="policy-entropy-kept") == pytest.approx(
        0.5 + math.log(math.e**3 + 4 * math.e**2), abs=1e-14
    )
    assert 0.5 + math.log(math.e**3 + 4 * math.e**2) == pytest.approx(4.4048324, abs=1e-7)
    # a terminal transition keeps only the reward; one TD step moves Q by eta_Q (y - Q)
    assert target(done=1.0, q_sampled=9.0) == pytest.approx(0.5)
    assert updates.td_step(1.0, 3.886294361, 0.01) == pytest.approx(0.02886294361)


@pytest.mark.parametrize(
    "q_expert, q_policy, alpha", [(3.0, 2.0, 1.0), (-1.0, 4.0, 0.2), (5.0, 5.0, 2.0)]
)
def test_eqb_closed_form_is_the_max_over_the_mixing_weight(q_expert, q_policy, alpha):
    w = np.linspace(1e-9, 1 - 1e-9, 2_000_001)
    objective = w * (q_policy - alpha * np.log(w)) + (1 - w) * (q_expert - alpha * np.log(1 - w))
    assert objective.max() == pytest.approx(recipes.eqb_value(q_expert, q_policy, alpha), abs=1e-9)
    w_star = recipes.eqb_mixing_weight(q_expert, q_policy, alpha)
    assert w[objective.argmax()] == pytest.approx(w_star, abs=1e-5)


def test_learner_update_by_hand():
    """One erb+eqb update on b = 2, depth 2, on the two expert transitions, checked by hand."""
    config = ToyConfig(branching=2, depth=2, batch_size=2, expert_fraction=1.0, policy_lr=0.1)
    learner = LaneLearner(config, "erb+eqb", np.array([0]))
    t = learner.tables
    root, node1 = learner.expert_state[0]
    t.reward[root, 0], t.reward[node1, 0], t.q[node1, 0] = 1.0, 2.0, 1.0
    # slot 0: root -(0)-> node 1, u = 0.9 samples a~' = 1; slot 1: node 1 -(0)-> leaf (done)
    learner.sac_update(np.array([[0, 1]]), np.array([0.9, 0.3]))
    q_root = 0.01 * (1.0 + math.log(math.e + 1))  # EQB: V = log(e^Q(1,0) + e^Q(1,1))
    q_node1 = 1.0 + 0.01 * (2.0 - 1.0)
    assert t.q[root] == pytest.approx([q_root, 0.0], abs=1e-15)
    assert t.q[node1] == pytest.approx([q_node1, 0.0], abs=1e-15)
    # uniform pi: dJ/dv_0 = 0.5 (Q_0 - J - log 0.5) = 0.25 (Q_0 - Q_1)
    assert t.logits[root] == pytest.approx([0.1 * 0.25 * q_root, -0.1 * 0.25 * q_root], abs=1e-15)
    assert t.logits[node1] == pytest.approx([0.025 * q_node1, -0.025 * q_node1], abs=1e-15)


def test_sac_target_update_by_hand():
    config = ToyConfig(branching=2, depth=2, batch_size=1, expert_fraction=1.0)
    learner = LaneLearner(config, "erb", np.array([0]))
    t = learner.tables
    root, node1 = learner.expert_state[0]
    t.reward[root, 0], t.q[node1] = 1.0, [1.0, 0.0]
    learner.sac_update(np.array([[0]]), np.array([0.9]))  # a~' = 1, log pi = -log 2
    assert t.q[root, 0] == pytest.approx(0.01 * (1.0 + 0.0 + LOG2), abs=1e-15)


@pytest.mark.parametrize("method", ["maxentirl", "erb", "erb+eqb"])
def test_vectorised_update_equals_per_transition_autograd_loop(method):
    config = ToyConfig(branching=3, depth=3, iterations=1, batch_size=24, sac_updates=3)
    seeds = np.array([4, 5])
    learner = LaneLearner(config, method, seeds, policy_lrs=np.array([0.05, 0.3]))
    for _ in range(6):
        learner.iteration()
    t = learner.tables
    scale, offset = learner.slot_sampling()
    rng = np.random.default_rng(0)
    slots = (rng.random(scale.shape) * scale).astype(np.int64) + offset
    u_next = rng.random(slots.size)
    before = t.q.copy(), t.reward.copy(), t.logits.copy()
    batch = learner.sac_update(slots, u_next)
    eqb_slot = learner.expert_slot & (method == "erb+eqb")
    use_eqb = eqb_slot & (batch[:, 3] == 0)
    q, logits = loop_sac_update(
        *before, batch, u_next, use_eqb, learner.slot_lr, config.q_lr, 1.0, 1.0, 1.0
    )
    assert t.q == pytest.approx(q, abs=1e-13)
    assert t.logits == pytest.approx(logits, abs=1e-13)


def test_soft_value_iteration_by_hand():
    solution = soft_value_iteration(TreeMDP(branching=2, depth=2))
    # node 1 pays 1 for its leftmost action; node 2 pays nothing; leaves are worth 0
    assert solution.v[1] == pytest.approx(math.log(math.e + 1))
    assert solution.v[2] == pytest.approx(LOG2)
    assert solution.q[0] == pytest.approx([1 + math.log(math.e + 1), LOG2])
    assert solution.policy.sum(axis=1) == pytest.approx(1.0)


def test_learner_critic_converges_to_soft_value_iteration():
    """With the reward frozen at the true reward and every transition in the buffer, SAC's
    policy evaluation and improvement settle on the soft-optimal values."""
    config = ToyConfig(
        branching=2, depth=2, batch_size=64, policy_lr=0.02, q_lr=0.05, sac_updates=1, rollouts=16
    )
    learner = LaneLearner(config, "maxentirl", np.array([0]))
    learner.collect()
    learner.collect()
    mdp = learner.mdp
    reference = soft_value_iteration(mdp)
    rows = learner.tables.rows(np.arange(mdp.n_internal))
    assert (rows > 0).all()  # every inner node was visited, so none reads the initial row
    learner.tables.reward[rows] = path_reward(mdp)
    for _ in range(3000):
        learner.sac_updates()
    assert learner.tables.q[rows] == pytest.approx(reference.q, abs=0.08)
    pi = updates.softmax_parts(learner.tables.logits[rows])[0]
    assert pi == pytest.approx(reference.policy, abs=0.03)
