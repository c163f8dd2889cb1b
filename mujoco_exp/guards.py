"""The critic's divergence guard: a bound on |Q| that no soft Q function of the learned reward
can exceed, and the check that stops a run whose critic passes it (a diverging critic need not
produce a NaN: at ERB fraction 1 its loss once reached 8e19)."""

from __future__ import annotations

import math

from mujoco_exp.config import IRLConfig
from mujoco_exp.nets import LOG_STD_MIN
from mujoco_exp.run_folder import Diverged

Q_MARGIN = 10.0  # a run stops when |Q| exceeds this many times its bound (``q_bound``)


def q_bound(config: IRLConfig, act_dim: int, act_limit: float, alpha: float) -> float:
    """A bound on |Q| that no soft Q function of the learned reward can exceed:
    (c + alpha h + alpha_E log 2) / (1 - gamma).

    Derivation. The critic's fixed point (Eq. 1) is Q(s, a) = r(s) + gamma E[Q(s', a') -
    alpha log pi(a'|s')], and E[-log pi(.|s')] is the entropy H of the policy at s'. With
    |r| <= c (``reward_clamp``) and |H| <= h at every state, |Q| <= (c + alpha h) / (1 - gamma)
    by induction over the backups. On EQB rows (Eq. 6) the soft maximum of two values exceeds
    their maximum by at most alpha_E log 2 per step, hence that term (with ``erb+eqb`` only).

    The entropy bound h. The actor (``mujoco_exp.nets.Actor``) is a = limit tanh(u) with
    u ~ N(mu, sigma^2) per action dimension and log sigma clamped to [LOG_STD_MIN,
    LOG_STD_MAX] = [-20, 2]; per dimension H = 1/2 log(2 pi e) + log sigma + log limit +
    E[log(1 - tanh(u)^2)]. From above, no density on [-limit, limit] has more entropy than the
    uniform one: H <= log(2 limit). From below, the Gaussian part is at least
    1/2 log(2 pi e) + LOG_STD_MIN + log limit (-18.6 for limit 1); the squashing term
    E[log(1 - tanh(u)^2)] <= 0 has no finite lower bound (about -2 |mu| for a saturated mean),
    so the entropy of a tanh-Gaussian is unbounded below and no exact bound exists. h takes
    the larger magnitude of the two bounds per dimension, times the action dimension, and
    leaves the squashing term to the margin: with Hopper's settings (c = 10, gamma = 0.99,
    alpha = 0.2, 3 dimensions) the bound is about 2100 and the run stops at 21000, which the
    squashing term alone would reach only at pre-tanh means of about 160, where float32 tanh
    saturated long before (|u| > 9). Normal runs have |Q| of about 1-100.

    ``alpha`` is SAC's current temperature (the config's, unless ``auto_alpha`` tunes it).
    """
    gauss_low = 0.5 * math.log(2 * math.pi * math.e) + LOG_STD_MIN + math.log(act_limit)
    h = act_dim * max(abs(gauss_low), abs(math.log(2 * act_limit)))
    recipe = config.recipe
    eqb = recipe.alpha_expert * math.log(2) if recipe.eqb else 0.0
    return (config.reward_clamp + alpha * h + eqb) / (1 - config.gamma)


def check_q_bound(row: dict[str, float], bound: float, where: str) -> None:
    """Stop a critic that diverges without a NaN (at ERB fraction 1 its loss once reached
    8e19): |Q| is read from the row's mean Q on expert and learner rows (a lower estimate of
    max |Q|, so the check never fires early)."""
    q = max((abs(row[k]) for k in ("expert_q", "learner_q") if math.isfinite(row[k])), default=0.0)
    if q > Q_MARGIN * bound:
        raise Diverged(
            f"the critic diverged {where}: mean |Q| = {q:.3g} exceeds "
            f"{Q_MARGIN:g}x its bound {bound:.3g} = (c + alpha h + alpha_E log 2) / "
            "(1 - gamma); the last good checkpoint is kept"
        )
