"""The paper's own description of one SAC update (Section 6), transition by transition, with
the policy gradient from PyTorch autograd ("The gradients are calculated using PyTorch
Autograd"). It computes the same update as ``LaneLearner.sac_update`` (same batch, same
sampled next actions, ``sum`` normalisation) and exists to check it and to time it
(``benchmarks/toytree_speed.py``). torch is imported only here.
"""

from __future__ import annotations

import numpy as np


def loop_sac_update(
    q: np.ndarray,
    reward: np.ndarray,
    logits: np.ndarray,
    batch: np.ndarray,
    u_next: np.ndarray,
    use_eqb: np.ndarray,
    lane_lr: np.ndarray,
    q_lr: float,
    gamma: float,
    alpha: float,
    alpha_expert: float,
) -> tuple[np.ndarray, np.ndarray]:
    """New (Q, logits) after one update on ``batch`` (rows: state, action, next state, done).

    Eq. 11-13 per transition with targets from the tables before the update (a batch), then
    Eq. 14-15 per transition with the gradient of E_{a~pi}[Q - alpha log pi] by autograd.
    ``u_next`` are the uniforms that pick a~' ~ pi(.|s') by inverting the CDF, as the
    vectorised learner does; ``lane_lr`` is each transition's eta_pi.
    """
    import torch

    q_t = torch.tensor(q, dtype=torch.float64)
    r_t = torch.tensor(reward, dtype=torch.float64)
    v_t = torch.tensor(logits, dtype=torch.float64)
    dq = torch.zeros_like(q_t)
    for k in range(len(batch)):
        s, a, s_next, done = (int(x) for x in batch[k])
        with torch.no_grad():
            logp_next = torch.log_softmax(v_t[s_next], dim=0)
            cdf = torch.cumsum(logp_next.exp(), dim=0)
            cdf[-1] = float("inf")
            a_next = int(torch.nonzero(cdf >= u_next[k])[0])
            if use_eqb[k]:  # Eq. 13
                value = alpha_expert * torch.logaddexp(
                    q_t[s_next, 0] / alpha_expert, q_t[s_next, a_next] / alpha_expert
                )
            else:  # Eq. 11
                value = q_t[s_next, a_next] - alpha * logp_next[a_next]
            target = r_t[s, a] + gamma * (1 - done) * value
            dq[s, a] += q_lr * (target - q_t[s, a])  # Eq. 12
    q_t = q_t + dq
    dv = torch.zeros_like(v_t)
    for k in range(len(batch)):
        s = int(batch[k, 0])
        v = v_t[s].clone().requires_grad_(True)
        logp = torch.log_softmax(v, dim=0)
        objective = (logp.exp() * (q_t[s] - alpha * logp)).sum()  # Eq. 14
        objective.backward()
        dv[s] += float(lane_lr[k]) * v.grad  # Eq. 15
    return q_t.numpy(), (v_t + dv).numpy()
