"""Reward objectives of the IRL outer loop: MaxEntIRL and f-IRL's FKL, RKL and JS.

Both are losses on the state-only reward r(s) (minimised with one full-batch step per
iteration), computed from trajectories of exactly T states (f-IRL's fixed horizon).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import torch
from torch import nn


def maxentirl_loss(r_learner: torch.Tensor, r_expert: torch.Tensor, horizon: int) -> torch.Tensor:
    """MaxEntIRL's reward loss (Algorithm 1, reward step; f-IRL's ``maxentirl_loss``):

        L(r) = T (mean_{s in learner} r(s) - mean_{s in expert} r(s)),

    whose gradient is the expert-minus-learner feature expectation of Algorithm 1, negated.
    """
    return horizon * (r_learner.mean() - r_expert.mean())


def f_divergence_loss(objective: str, logits: torch.Tensor, rewards: torch.Tensor) -> torch.Tensor:
    """f-IRL's reward loss (Ni et al., 2020, Theorem 4.1, sample-covariance form):

        L(r) = (1/T) Cov_tau( sum_t -h(l(s_t)), sum_t r(s_t) ),

    over trajectories tau (rows, T states each), where l(s) = log rho_E(s)/rho_theta(s) is the
    discriminator's logit and h = exp (FKL), identity (RKL) or softplus (JS).
    """
    h = {"fkl": torch.exp, "rkl": lambda x: x, "js": nn.functional.softplus}[objective]
    t1 = -h(logits).sum(1)
    t2 = rewards.sum(1)
    return ((t1 * t2).mean() - t1.mean() * t2.mean()) / logits.shape[1]


class Discriminator(nn.Module):
    """f-IRL's discriminator (``ResNetAIRLDisc`` in firl/models/discrim.py, with the ``disc:``
    block of its MuJoCo configs), classifying expert (label 1) vs learner (label 0) states; its
    logit estimates log rho_E(s) / rho_theta(s). A first Linear(obs, width) with no activation,
    ``blocks`` residual blocks x = x + tanh(Linear(width, width)) (f-IRL's num_layer_blocks - 1:
    2, Ant 5), no batch norm, then Linear(width, 1), the logit clamped to [-clamp, clamp]."""

    def __init__(self, obs_dim: int, width: int = 128, blocks: int = 2, clamp: float = 10.0):
        super().__init__()
        self.inp = nn.Linear(obs_dim, width)
        self.blocks = nn.ModuleList(
            nn.Sequential(nn.Linear(width, width), nn.Tanh()) for _ in range(blocks)
        )
        self.out = nn.Linear(width, 1)
        self.clamp = clamp

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        h = self.inp(obs)
        for block in self.blocks:
            h = h + block(h)
        return self.out(h).squeeze(-1).clamp(-self.clamp, self.clamp)


class ReluDiscriminator(nn.Module):
    """The discriminator of the f-IRL runs made before f-IRL's own (``--disc-net relu``, what
    a config.json without ``disc_net`` used): Linear(obs, width), ``blocks`` residual blocks
    x = x + Linear(ReLU(Linear(ReLU(x)))), then Linear(ReLU(x), 1), with no clamp."""

    def __init__(self, obs_dim: int, width: int = 128, blocks: int = 3):
        super().__init__()
        self.inp = nn.Linear(obs_dim, width)
        self.blocks = nn.ModuleList(
            nn.Sequential(nn.ReLU(), nn.Linear(width, width), nn.ReLU(), nn.Linear(width, width))
            for _ in range(blocks)
        )
        self.out = nn.Sequential(nn.ReLU(), nn.Linear(width, 1))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        h = self.inp(obs)
        for block in self.blocks:
            h = h + block(h)
        return self.out(h).squeeze(-1)


def make_discriminator(name: str, obs_dim: int, blocks: int) -> nn.Module:
    """The discriminator ``--disc-net`` names (``mujoco_exp.config.DISC_NETS``): ``firl``
    with ``blocks`` residual blocks, or ``relu`` (its three blocks)."""
    if name == "firl":
        return Discriminator(obs_dim, blocks=blocks)
    if name == "relu":
        return ReluDiscriminator(obs_dim)
    raise ValueError(f"unknown discriminator {name!r}")


@contextmanager
def flushed_denormals() -> Iterator[None]:
    """Flush denormal floats to zero inside the block (off again after it, torch's default).

    A trained discriminator's gradients underflow to denormals (measured on the ``relu`` one),
    which CPUs compute many times slower: its 1200 steps took 2.6x as long as a fresh one's
    (44.8 s against 17.1 s with flushing, same trained weights, one CPU core). It changes the
    arithmetic only where values fall below 1e-38, float32's normal range, though a run with it
    is not bit-identical to one without."""
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


def train_discriminator(
    disc: nn.Module,
    optimizer: torch.optim.Optimizer,
    expert_states: torch.Tensor,
    learner_states: torch.Tensor,
    steps: int,
    batch: int,
    rng: np.random.Generator,
) -> float:
    """``steps`` binary cross-entropy steps on ``batch`` states of each class; mean loss."""
    labels = torch.cat([torch.ones(batch), torch.zeros(batch)]).to(expert_states.device)
    total = 0.0
    with flushed_denormals():
        for _ in range(steps):
            e = expert_states[rng.integers(0, len(expert_states), batch)]
            g = learner_states[rng.integers(0, len(learner_states), batch)]
            logits = disc(torch.cat([e, g]))
            loss = nn.functional.binary_cross_entropy_with_logits(logits, labels)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += float(loss.detach())
    return total / steps
