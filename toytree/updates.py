"""The tabular learner's updates, Section 6 (Eq. 8-14), as pure numpy functions.

The critic targets themselves (SAC's y, Eq. 8/1, and EQB's y_E, Eq. 10/4) come from
``toytree.recipes``; this module adds the tabular steps around them. Arrays carry the actions
on their last axis; any leading axes (lanes, batch) broadcast.
"""

from __future__ import annotations

import numpy as np

from toytree import recipes


def log_softmax(logits: np.ndarray) -> np.ndarray:
    """log pi(a|s) of the softmax policy with logits v_pi (Section 6)."""
    shifted = logits - logits.max(axis=-1, keepdims=True)
    return shifted - np.log(np.exp(shifted).sum(axis=-1, keepdims=True))


def sample_actions(logits: np.ndarray, u: np.ndarray) -> np.ndarray:
    """a ~ softmax(logits), by inverting the CDF at uniforms ``u`` (shape: logits minus last)."""
    cdf = np.cumsum(np.exp(log_softmax(logits)), axis=-1)
    return np.minimum((cdf < u[..., None]).sum(axis=-1), logits.shape[-1] - 1)


def policy_objective(logits: np.ndarray, q: np.ndarray, alpha: float) -> np.ndarray:
    """Eq. 12:  J(s) = E_{a ~ pi(.|s)}[Q(s, a) - alpha log pi(a|s)]  (the soft value of pi)."""
    logp = log_softmax(logits)
    return (np.exp(logp) * (q - alpha * logp)).sum(axis=-1)


def policy_gradient(logits: np.ndarray, q: np.ndarray, alpha: float) -> np.ndarray:
    """Exact gradient of Eq. 12 with respect to the logits v_pi, used by Eq. 13:

        dJ/dv_j = pi_j (Q_j - alpha log pi_j - J),

    (the derivative of -alpha log pi sums to zero under pi, so it leaves no extra term).
    """
    logp = log_softmax(logits)
    pi = np.exp(logp)
    soft_q = q - alpha * logp
    return pi * (soft_q - (pi * soft_q).sum(axis=-1, keepdims=True))


def bc_gradient(logits: np.ndarray, action: np.ndarray) -> np.ndarray:
    """Behaviour cloning: gradient of log pi(a_E|s) with respect to the logits, onehot - pi."""
    onehot = np.arange(logits.shape[-1]) == np.asarray(action)[..., None]
    return onehot - np.exp(log_softmax(logits))


def critic_targets(
    reward: np.ndarray,
    done: np.ndarray,
    q_next: np.ndarray,
    logits_next: np.ndarray,
    sampled_next: np.ndarray,
    expert_next: np.ndarray,
    use_eqb: np.ndarray,
    gamma: float,
    alpha: float,
    alpha_expert: float,
    keep_eqb_entropy: bool,
) -> np.ndarray:
    """Targets of Eq. 8 (SAC) and, where ``use_eqb``, Eq. 10 (EQB) for a batch of transitions.

    ``q_next`` and ``logits_next`` are the rows of s' (any finite filler at leaves, where
    ``done`` is 1); ``sampled_next`` is a~' ~ pi(.|s'); ``expert_next`` is a'_E (any valid action
    where ``use_eqb`` is False).
    """
    logp_next = log_softmax(logits_next)
    q_pi = np.take_along_axis(q_next, sampled_next[..., None], axis=-1)[..., 0]
    logp_pi = np.take_along_axis(logp_next, sampled_next[..., None], axis=-1)[..., 0]
    q_expert = np.take_along_axis(q_next, expert_next[..., None], axis=-1)[..., 0]
    if not keep_eqb_entropy:
        return recipes.bootstrapped_target(
            reward, done, q_pi, logp_pi, q_expert, use_eqb, gamma, alpha, alpha_expert
        )
    logp_expert = np.take_along_axis(logp_next, expert_next[..., None], axis=-1)[..., 0]
    v_kept = recipes.eqb_value_with_entropy(q_expert, logp_expert, q_pi, logp_pi, alpha_expert)
    return np.where(
        use_eqb,
        recipes.eqb_target(reward, done, v_kept, gamma),
        recipes.sac_target(reward, done, q_pi, logp_pi, gamma, alpha),
    )


def td_step(q_sa: np.ndarray, target: np.ndarray, q_lr: float) -> np.ndarray:
    """Eq. 9 / 11, the step of the tabular critic: eta_Q (y - Q(s, a)) (added to Q(s, a))."""
    return q_lr * (target - q_sa)


def reward_step(
    expert_visits: np.ndarray, learner_visits: np.ndarray, reward_lr: float
) -> np.ndarray:
    """Eq. 14: raise r on expert pairs and lower it on learner pairs, by eta_r times the weights.

    ``expert_visits`` and ``learner_visits`` are the pair weights chosen by
    ``ToyConfig.reward_weighting`` (per-trajectory visit means, set indicators or raw counts).
    """
    return reward_lr * (expert_visits - learner_visits)
