"""Expert bootstrapping recipes, written once for every learner in the project.

ERB, expert replay bootstrapping (Section 4, Algorithm 1): a fixed fraction of every SAC batch is
expert transitions, the total batch size unchanged.

EQB, expert Q bootstrapping (Section 5, Eq. 4-7): on expert transitions the critic's target uses
a soft maximum over the expert's next action a'_E and the policy's sampled next action a~'.

Equation numbers are those of the paper as its LaTeX source compiles (every line of an align is
numbered): (1) SAC target y, (2) critic loss, (3) policy objective, (4) EQB target y_E,
(5) Q_m = min of the target critics, (6) V_EQB, (7) the EQB loss L_EQB, (8)-(10) the derivation,
(11)-(16) the toy tree learner. Some texts count V_EQB as Eq. 7; the names below are unambiguous.

Every function is pure and works on numpy arrays and torch tensors alike (torch is never
imported here), so ``toytree`` (numpy tables) and ``mujoco_exp`` (torch networks) share the code.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

Array = Any  # numpy.ndarray or torch.Tensor, or a Python float


def _is_torch(x: Array) -> bool:
    return type(x).__module__.split(".")[0] == "torch"


def _logaddexp(a: Array, b: Array) -> Array:
    return a.logaddexp(b) if _is_torch(a) else np.logaddexp(a, b)


def _maximum(a: Array, b: Array) -> Array:
    return a.maximum(b) if _is_torch(a) else np.maximum(a, b)


def _where(mask: Array, a: Array, b: Array) -> Array:
    if _is_torch(a):
        import torch  # only reached when the caller already uses torch

        return torch.where(mask, a, b)
    return np.where(mask, a, b)


# --------------------------------------------------------------------------------------------
# Critic targets
# --------------------------------------------------------------------------------------------


def soft_value(q_targ: Array, logp: Array, alpha: float) -> Array:
    """The entropy-regularised value of one sampled next action, the bracket of Eq. 1:

    Q_m(s', a') - alpha log pi(a'|s').
    """
    return q_targ - alpha * logp


def sac_target(
    reward: Array, done: Array, q_pi_targ: Array, logp_pi: Array, gamma: float, alpha: float
) -> Array:
    """SAC's critic target, Eq. 1:  y = r + gamma (1 - d) (Q_m(s', a~') - alpha log pi(a~'|s')).

    ``q_pi_targ`` is Q_m(s', a~') (Eq. 5: the min over target critics) at a~' ~ pi(.|s'), and
    ``done`` is d: 1 only on real termination, so time-limit truncation still bootstraps.
    """
    return reward + gamma * (1 - done) * soft_value(q_pi_targ, logp_pi, alpha)


def eqb_value(q_expert_targ: Array, q_pi_targ: Array, alpha: float) -> Array:
    """EQB's soft value of the meta-policy V_EQB, Eq. 6 (and Eq. 10, the best meta-policy's value):

        V_EQB(s', a~', a'_E) = alpha log( exp(Q_m(s', a'_E) / alpha) + exp(Q_m(s', a~') / alpha) ).

    Computed as ``alpha * logaddexp(.)``, so it is exact and finite for any magnitude of Q
    (no overflow at |Q| = 1e6). It is at least max(Q_m(s', a'_E), Q_m(s', a~')) and at most that
    plus alpha log 2.
    """
    if alpha <= 0:
        raise ValueError(f"alpha must be positive, got {alpha}")
    return alpha * _logaddexp(q_expert_targ / alpha, q_pi_targ / alpha)


def eqb_value_with_entropy(
    q_expert_targ: Array, logp_expert: Array, q_pi_targ: Array, logp_pi: Array, alpha: float
) -> Array:
    """EQB's value with the entropy terms kept, Eq. 22 (the closed form before they are dropped):

        V = alpha log( exp((Q_m(s', a~') - alpha log pi(a~'|s')) / alpha)
                       + exp((Q_m(s', a'_E) - alpha log pi(a'_E|s')) / alpha) ).

    The paper uses Eq. 6/10 (``eqb_value``); this form is kept for the sensitivity study.
    """
    return eqb_value(
        soft_value(q_expert_targ, logp_expert, alpha), soft_value(q_pi_targ, logp_pi, alpha), alpha
    )


def eqb_mixing_weight(q_expert_targ: Array, q_pi_targ: Array, alpha: float) -> Array:
    """The meta-policy's probability w of the policy's action a~', Eq. 21 (closed form):

        w = 1 / (1 + exp((Q_m(s', a'_E) - Q_m(s', a~')) / alpha)),

    and 1 - w is the weight of the expert's action. It maximises
    w (Q_m(s', a~') - alpha log w) + (1 - w) (Q_m(s', a'_E) - alpha log(1 - w)), whose maximum
    is ``eqb_value``.
    """
    gap = (q_pi_targ - q_expert_targ) / alpha
    return gap.sigmoid() if _is_torch(gap) else 0.5 * (1.0 + np.tanh(0.5 * gap))


def eqb_target(reward: Array, done: Array, v_eqb: Array, gamma: float) -> Array:
    """EQB's critic target on expert transitions y_E, Eq. 4:

    y_E = r + gamma (1 - d) V_EQB(s', a~', a'_E).
    """
    return reward + gamma * (1 - done) * v_eqb


EQB_VALUES = (
    "soft-max",
    "soft-max-minus-log2",
    "hard-max",
    "entropy-kept",
    "policy-entropy-kept",
    "sac-plus-bonus",
)
"""The values V that ``expert_row_value`` can put into y_E. ``soft-max`` is the paper's (Eq. 6);
the others are the ablations of the EQB stability study, each one change away from it."""


def expert_row_value(
    variant: str,
    q_expert_targ: Array,
    q_pi_targ: Array,
    logp_pi: Array,
    alpha: float,
    alpha_expert: float,
    logp_expert: Array | None = None,
) -> Array:
    """The next-state value V in y_E = r + gamma (1 - d) V (Eq. 4) on EQB rows, by ``variant``:

    soft-max             V_EQB (Eq. 6), the paper's EQB;
    soft-max-minus-log2  V_EQB - alpha_E log 2: the soft maximum without its optimism
                         (equal to the hard max when Q_m(s', a'_E) = Q_m(s', a~'));
    hard-max             max(Q_m(s', a'_E), Q_m(s', a~')), the alpha_E -> 0 limit of Eq. 6;
    entropy-kept         the appendix's value with the -alpha_E log pi terms kept (Eq. 22,
                         ``eqb_value_with_entropy``; needs ``logp_expert`` = log pi(a'_E|s'));
    policy-entropy-kept  alpha_E log(exp(Q_m(s', a'_E) / alpha_E)
                                     + exp((Q_m(s', a~') - alpha log pi(a~'|s')) / alpha_E)):
                         the soft maximum over the expert's action and SAC's own value (Eq. 1),
                         so expert rows pay the policy's entropy penalty that learner rows pay;
    sac-plus-bonus       Q_m(s', a~') - alpha log pi(a~'|s') + alpha_E log 2: SAC's own value
                         (Eq. 1) plus the largest bonus the soft maximum can add, without a'_E.
    """
    if variant == "soft-max":
        return eqb_value(q_expert_targ, q_pi_targ, alpha_expert)
    if variant == "soft-max-minus-log2":
        return eqb_value(q_expert_targ, q_pi_targ, alpha_expert) - alpha_expert * np.log(2.0)
    if variant == "hard-max":
        return _maximum(q_expert_targ, q_pi_targ)
    if variant == "entropy-kept":
        if logp_expert is None:
            raise ValueError("entropy-kept needs log pi(a'_E|s') (logp_expert)")
        return eqb_value_with_entropy(q_expert_targ, logp_expert, q_pi_targ, logp_pi, alpha_expert)
    if variant == "policy-entropy-kept":
        return eqb_value(q_expert_targ, soft_value(q_pi_targ, logp_pi, alpha), alpha_expert)
    if variant == "sac-plus-bonus":
        return soft_value(q_pi_targ, logp_pi, alpha) + alpha_expert * np.log(2.0)
    raise ValueError(f"unknown EQB value {variant!r}; choose from {', '.join(EQB_VALUES)}")


def bootstrapped_target(
    reward: Array,
    done: Array,
    q_pi_targ: Array,
    logp_pi: Array,
    q_expert_targ: Array,
    use_eqb: Array,
    gamma: float,
    alpha: float,
    alpha_expert: float,
    variant: str = "soft-max",
    logp_expert: Array | None = None,
) -> Array:
    """The per-transition target of the EQB objective L_EQB, Eq. 7:

        y_E(r, s', d)  (Eq. 4, with V_EQB at entropy weight ``alpha_expert``)  where ``use_eqb``,
        y(r, s', d)    (Eq. 1, at entropy weight ``alpha``)                    elsewhere.

    ``use_eqb`` is a boolean mask: True on expert transitions whose next expert action a'_E
    exists. Where it is False, ``q_expert_targ`` (and ``logp_expert``) are ignored (any finite
    filler will do). ``variant`` replaces V_EQB by one of ``expert_row_value``'s ablations.
    """
    y = sac_target(reward, done, q_pi_targ, logp_pi, gamma, alpha)
    v = expert_row_value(
        variant, q_expert_targ, q_pi_targ, logp_pi, alpha, alpha_expert, logp_expert
    )
    return _where(use_eqb, eqb_target(reward, done, v, gamma), y)


# --------------------------------------------------------------------------------------------
# Batches
# --------------------------------------------------------------------------------------------


def erb_split(batch_size: int, expert_fraction: float) -> tuple[int, int]:
    """How many expert and learner transitions an ERB batch of ``batch_size`` holds (Algorithm 1,
    B_P = B_E u B_P): round(fraction * size) expert ones, the rest learner ones, same total."""
    if not 0.0 <= expert_fraction <= 1.0:
        raise ValueError(f"expert fraction must be in [0, 1], got {expert_fraction}")
    if batch_size < 1:
        raise ValueError(f"batch size must be positive, got {batch_size}")
    n_expert = int(round(batch_size * expert_fraction))
    return n_expert, batch_size - n_expert


def erb_batch(
    expert: Mapping[str, Array],
    learner: Mapping[str, Array],
    batch_size: int,
    expert_fraction: float,
    rng: np.random.Generator,
    learner_size: int | None = None,
) -> dict[str, Array]:
    """Sample an ERB batch (Algorithm 1): expert transitions first, then learner transitions.

    ``expert`` and ``learner`` map field names to arrays (or tensors) with transitions on the
    first axis; ``learner_size`` is how many rows of ``learner`` are filled (a ring buffer),
    all of them by default. Both are sampled uniformly with replacement. The result holds every
    field of ``learner``, plus ``is_expert`` (a boolean mask) and each field found only in
    ``expert`` (for example the next expert action), zero-filled on the learner rows.
    """
    n_expert, n_learner = erb_split(batch_size, expert_fraction)
    n_expert_data = len(next(iter(expert.values())))
    n_learner_data = len(next(iter(learner.values()))) if learner_size is None else learner_size
    if n_expert and n_expert_data == 0 or n_learner and n_learner_data == 0:
        raise ValueError("cannot sample an ERB batch from an empty buffer")
    i_expert = rng.integers(0, max(n_expert_data, 1), size=n_expert)
    i_learner = rng.integers(0, max(n_learner_data, 1), size=n_learner)
    batch: dict[str, Array] = {}
    for key, values in learner.items():
        batch[key] = _concat(expert[key][i_expert], values[i_learner])
    for key in expert.keys() - learner.keys():
        part = expert[key][i_expert]
        batch[key] = _concat(part, _zeros_like_rows(part, n_learner))
    flags = np.arange(batch_size) < n_expert
    any_value = next(iter(batch.values()))
    batch["is_expert"] = _as_backend(flags, any_value)
    return batch


def _concat(a: Array, b: Array) -> Array:
    if _is_torch(a):
        import torch

        return torch.cat([a, b])
    return np.concatenate([a, b])


def _zeros_like_rows(part: Array, n_rows: int) -> Array:
    if _is_torch(part):
        return part.new_zeros((n_rows, *part.shape[1:]))
    return np.zeros((n_rows, *part.shape[1:]), dtype=part.dtype)


def _as_backend(flags: np.ndarray, like: Array) -> Array:
    if _is_torch(like):
        import torch

        return torch.as_tensor(flags, device=like.device)
    return flags


# --------------------------------------------------------------------------------------------
# Neighbours and schedules: SQIL, and recipes that change over the iterations
# --------------------------------------------------------------------------------------------


def sqil_reward(is_expert: Array) -> Array:
    """SQIL's reward (Reddy et al., 2019, Algorithm 1): r = 1 on expert transitions and r = 0
    on the learner's, in place of a learned r(s); with ERB batches and the plain SAC target
    (Eq. 1) this is SQIL with SAC. The imitation baseline EQB is measured against: a constant
    bonus on expert rows and no reward learning."""
    return is_expert * 1.0 if _is_torch(is_expert) else is_expert.astype(np.float32)


def linear_schedule(start: float, end: float, iteration: int, over: int) -> float:
    """A value that moves linearly from ``start`` in iteration 1 to ``end`` from iteration
    ``over + 1`` on (``iteration`` counts the iterations already done; ``over`` = 0 keeps
    ``start``). Used to anneal EQB to ERB and to decay the expert fraction (Hybrid IRL,
    Ren et al., 2024, decays its expert share)."""
    if over <= 0:
        return start
    return start + (end - start) * min(1.0, iteration / over)


def first_rows(mask: Array, share: float) -> Array:
    """``mask`` with only its first round(share * count) True entries kept: a share of a
    batch's EQB rows (the rows are sampled uniformly, so the first ones are a uniform pick)."""
    count = int(round(share * float(mask.sum())))
    return mask & (mask.cumsum(0) <= count)
