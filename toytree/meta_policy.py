"""EQB's meta-policy (Section 5.1 and the appendix): the objective whose maximum is V_EQB.

The recipes (``toytree.recipes.eqb_value``, ``eqb_mixing_weight``) use the closed forms; this
module writes the objective they maximise, so notebook 3 and the tests can check the closed forms
by brute force. Plain numpy: no learner and no matplotlib, and ``toytree.recipes`` does not
import it.
"""

from __future__ import annotations

import numpy as np


def meta_policy_objective(
    w: np.ndarray,
    q_policy: float,
    q_expert: float,
    alpha: float,
    logp_policy: float = 0.0,
    logp_expert: float = 0.0,
) -> np.ndarray:
    """The entropy-regularised value of the meta-policy that plays the policy's action a~' with
    probability w and the expert's a'_E with 1 - w: the bracket of Eq. 9,

        w (Q_m(s, a~') - alpha log w) + (1 - w) (Q_m(s, a'_E) - alpha log(1 - w)),

    and with ``logp_policy``/``logp_expert`` (log pi of the two actions) the bracket of Eq. 19,
    which keeps the continuous-density terms - alpha log pi(.|s).
    """
    w = np.asarray(w, dtype=np.float64)
    soft_policy = q_policy - alpha * logp_policy
    soft_expert = q_expert - alpha * logp_expert
    return w * (soft_policy - alpha * np.log(w)) + (1 - w) * (soft_expert - alpha * np.log1p(-w))


def brute_force_meta_value(
    q_policy: float, q_expert: float, alpha: float, n_grid: int = 200_001, **logps: float
) -> tuple[float, float]:
    """max over w of ``meta_policy_objective`` on a grid of w in (0, 1): (best w, its value).

    The check of the closed forms (Eq. 10 and 21, 22) by brute force, with no calculus."""
    w = np.linspace(0.0, 1.0, n_grid)[1:-1]
    values = meta_policy_objective(w, q_policy, q_expert, alpha, **logps)
    best = int(np.argmax(values))
    return float(w[best]), float(values[best])
