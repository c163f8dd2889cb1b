"""The tabular learner's updates, Section 6 (Eq. 11-16), as pure numpy functions.

Equation numbers are those of the paper's LaTeX source as it compiles (every line of an align
is numbered), as in ``toytree/recipes.py`` and ``book/equations.md``: the toy's (11)-(16).
Texts that number only some lines of the aligns call the same equations Eq. 10-14, so the
function names below are the unambiguous reference.

The critic targets themselves (SAC's y, Eq. 11, and EQB's y_E, Eq. 13) come from
``toytree.recipes``; this module adds the tabular steps around them. Arrays carry the actions
on their last axis; leading axes (lanes, batch) broadcast.

Softmax logits are exponentiated without the usual max-shift, because that shift costs a
reduction per call and is not needed here: every update of the logits (Eq. 15, and the BC
gradient) sums to zero over actions, so each state's logits keep their initial sum and stay
within a few tens of units of it in any run that does not diverge. A run that does diverge
produces inf/NaN, which training reports as an error.
"""

from __future__ import annotations

import numpy as np

from toytree import recipes


def row_sum(x: np.ndarray) -> np.ndarray:
    """Sum over the last (action) axis. ``einsum`` is several times faster than ``sum`` along a
    short axis, and unlike a BLAS product its result for a row never depends on the other
    rows, which keeps a seed's curve bit-identical whatever runs beside it."""
    return np.einsum("...j->...", x)


def softmax_parts(logits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """pi(.|s) and log pi(.|s) of the softmax policy with logits v_pi (Section 6)."""
    weights = np.exp(logits)
    total = row_sum(weights)[..., None]
    return weights / total, logits - np.log(total)


def sample_actions(logits: np.ndarray, u: np.ndarray) -> np.ndarray:
    """a ~ softmax(logits) by inverting the CDF at uniforms ``u`` (one per row of ``logits``,
    shape: logits minus the last axis)."""
    cdf = np.cumsum(np.exp(logits), axis=-1)
    # the first action whose cumulative weight reaches u * total (the last one always does)
    return np.argmin(cdf < (u * cdf[..., -1])[..., None], axis=-1)


def policy_objective(logits: np.ndarray, q: np.ndarray, alpha: float) -> np.ndarray:
    """Eq. 14:  J(s) = E_{a ~ pi(.|s)}[Q(s, a) - alpha log pi(a|s)]  (the soft value of pi)."""
    pi, logp = softmax_parts(logits)
    return row_sum(pi * (q - alpha * logp))


def policy_gradient(logits: np.ndarray, q: np.ndarray, alpha: float) -> np.ndarray:
    """Exact gradient of Eq. 14 with respect to the logits v_pi, as used by Eq. 15:

        dJ/dv_j = pi_j (Q_j - alpha log pi_j - J),

    (the derivative of -alpha log pi sums to zero under pi, so it leaves no extra term).
    The gradient sums to zero over actions.
    """
    return policy_gradient_at(*softmax_parts(logits), q, alpha)


def policy_gradient_at(pi: np.ndarray, logp: np.ndarray, q: np.ndarray, alpha: float):
    """``policy_gradient`` from pi and log pi already computed."""
    soft_q = q - alpha * logp
    return pi * (soft_q - row_sum(pi * soft_q)[..., None])


def bc_gradient(pi: np.ndarray, action: np.ndarray | int) -> np.ndarray:
    """Behaviour cloning: gradient of log pi(a_E|s) with respect to the logits, onehot - pi
    (``pi``: the policy's probabilities at s)."""
    onehot = np.arange(pi.shape[-1]) == np.asarray(action)[..., None]
    return onehot - pi


def critic_targets(
    reward: np.ndarray,
    done: np.ndarray,
    q_sampled: np.ndarray,
    logp_sampled: np.ndarray,
    q_expert: np.ndarray | None,
    logp_expert: np.ndarray | None,
    use_eqb: np.ndarray | None,
    gamma: float,
    alpha: float,
    alpha_expert: float,
    eqb_value: str = "soft-max",
) -> np.ndarray:
    """Critic targets for a batch: Eq. 11 (SAC), and Eq. 13 (EQB) where ``use_eqb``.

    ``q_sampled`` and ``logp_sampled`` are Q(s', a~') and log pi(a~'|s') at a~' ~ pi(.|s');
    ``q_expert`` is Q(s', a'_E) and ``logp_expert`` log pi(a'_E|s') (needed by the
    ``entropy-kept`` value only). ``use_eqb`` None means plain SAC targets everywhere;
    ``eqb_value`` is the value on EQB rows (``recipes.expert_row_value``; the paper's is Eq. 13).
    """
    if use_eqb is None:
        return recipes.sac_target(reward, done, q_sampled, logp_sampled, gamma, alpha)
    return recipes.bootstrapped_target(
        reward,
        done,
        q_sampled,
        logp_sampled,
        q_expert,
        use_eqb,
        gamma,
        alpha,
        alpha_expert,
        eqb_value,
        logp_expert,
    )


def td_step(q_sa: np.ndarray, target: np.ndarray, q_lr: float) -> np.ndarray:
    """Eq. 12, the step of the tabular critic: eta_Q (y - Q(s, a)) (added to Q(s, a))."""
    return q_lr * (target - q_sa)


def reward_step(expert_weight: float, learner_weight: float, reward_lr: float) -> float:
    """Eq. 16: r(s, a) += eta_r (w_E(s, a) - w_L(s, a)), raising r on expert pairs and lowering
    it on learner pairs; the weights w are chosen by ``ToyConfig.reward_weighting``."""
    return reward_lr * (expert_weight - learner_weight)
