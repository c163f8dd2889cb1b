"""Networks: the tanh-Gaussian actor, the twin critics, the state-only reward r(s).

The twin critics are one module holding both Q networks as stacked weights, so both run in one
batched matrix multiply per layer (half the per-op dispatch cost of two separate MLPs on CPU).
``NumpyActor`` runs the actor's forward pass in numpy on views of the torch weights: acting at
batch 1 is about 4x cheaper than a torch call (measured on this project's 2-core machine: about
40 us vs 184 us per call; ``benchmarks/mujoco_rollout_speed.py`` times rollouts both ways).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from mujoco_exp.config import REWARD_NETS

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0
_HALF_LOG_2PI = 0.5 * math.log(2 * math.pi)


def mlp(sizes: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def tanh_gaussian_logp(u: torch.Tensor, mu: torch.Tensor, log_std: torch.Tensor) -> torch.Tensor:
    """log pi(a|s) of a = tanh(u), u ~ N(mu, std): Gaussian log-density minus the tanh Jacobian
    sum log(1 - tanh(u)^2), written as 2 (log 2 - u - softplus(-2u)) for numerical stability
    (SAC paper, Appendix C; Spinning Up's form)."""
    gauss = (-0.5 * ((u - mu) / log_std.exp()) ** 2 - log_std - _HALF_LOG_2PI).sum(-1)
    jacobian = (2 * (math.log(2) - u - nn.functional.softplus(-2 * u))).sum(-1)
    return gauss - jacobian


class Actor(nn.Module):
    """Squashed Gaussian policy: a = act_limit * tanh(mu(s) + std(s) * eps)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, act_limit: float):
        super().__init__()
        self.body = mlp([obs_dim, hidden, hidden])
        self.body.append(nn.ReLU())
        self.mu = nn.Linear(hidden, act_dim)
        self.log_std = nn.Linear(hidden, act_dim)
        self.act_limit = act_limit

    def forward(
        self, obs: torch.Tensor, deterministic: bool = False
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Returns (action, log pi(action|obs)); the action is reparameterised (differentiable)."""
        h = self.body(obs)
        mu = self.mu(h)
        log_std = self.log_std(h).clamp(LOG_STD_MIN, LOG_STD_MAX)
        u = mu if deterministic else mu + log_std.exp() * torch.randn_like(mu)
        return self.act_limit * torch.tanh(u), tanh_gaussian_logp(u, mu, log_std)

    def log_prob(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """log pi(action|obs) of a given action (the expert's a'_E, say). tanh is inverted on
        actions clipped to 1 - 1e-6 of the limit, where a deterministic expert's saturated
        actions would otherwise give an infinite pre-image."""
        h = self.body(obs)
        mu = self.mu(h)
        log_std = self.log_std(h).clamp(LOG_STD_MIN, LOG_STD_MAX)
        u = torch.atanh((action / self.act_limit).clamp(-1 + 1e-6, 1 - 1e-6))
        return tanh_gaussian_logp(u, mu, log_std)


class TwinQ(nn.Module):
    """Q_1 and Q_2 as one stacked MLP: weights of shape (2, in, out), evaluated with baddbmm."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, n_critics: int = 2):
        super().__init__()
        sizes = [obs_dim + act_dim, hidden, hidden, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for n_in, n_out in zip(sizes[:-1], sizes[1:], strict=True):
            # nn.Linear's default init (Kaiming uniform with a = sqrt 5), per critic.
            bound = 1 / math.sqrt(n_in)
            self.weights.append(
                nn.Parameter(torch.empty(n_critics, n_in, n_out).uniform_(-bound, bound))
            )
            self.biases.append(
                nn.Parameter(torch.empty(n_critics, 1, n_out).uniform_(-bound, bound))
            )

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Returns Q of shape (n_critics, batch)."""
        x = torch.cat([obs, action], -1).expand(len(self.weights[0]), -1, -1)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = torch.baddbmm(b, x, w)
            if i < last:
                x = x.relu()
        return x.squeeze(-1)


class RewardNet(nn.Module):
    """State-only reward r(s), output clamped to [-clamp, clamp] (f-IRL).

    ``firl`` (default) is f-IRL's ``MLPReward`` with hidden sizes [hidden, hidden]: a first
    Linear with no activation after it, then Linear + ReLU, then the output Linear (three
    Linear layers, one ReLU). ``mlp`` is the plain Linear-ReLU-Linear-ReLU-Linear MLP that this
    project used before it matched f-IRL's layer structure (kept to read the older runs).
    """

    def __init__(self, obs_dim: int, hidden: int, clamp: float, structure: str = "firl"):
        super().__init__()
        if structure == "firl":
            self.net = nn.Sequential(
                nn.Linear(obs_dim, hidden),
                nn.Linear(hidden, hidden),
                nn.ReLU(),
                nn.Linear(hidden, 1),
            )
        elif structure == "mlp":
            self.net = mlp([obs_dim, hidden, hidden, 1])
        else:
            raise ValueError(f"unknown reward net {structure!r}; choose from {REWARD_NETS}")
        self.clamp = clamp

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs).squeeze(-1).clamp(-self.clamp, self.clamp)


class NumpyActor:
    """The actor's forward pass in numpy, reading the torch weights in place (no copies: the
    optimiser updates the parameters in place, so these views always hold the current actor).
    Only valid for an actor on the CPU."""

    def __init__(self, actor: Actor):
        linears = [m for m in actor.body if isinstance(m, nn.Linear)]
        as_np = [(m.weight.detach().numpy(), m.bias.detach().numpy()) for m in linears]
        self.hidden = as_np
        self.mu = (actor.mu.weight.detach().numpy(), actor.mu.bias.detach().numpy())
        self.log_std = (actor.log_std.weight.detach().numpy(), actor.log_std.bias.detach().numpy())
        self.act_limit = actor.act_limit

    def __call__(self, obs: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
        """Action for one observation; deterministic (tanh of the mean) when ``rng`` is None."""
        h = obs.astype(np.float32)
        for w, b in self.hidden:
            h = np.maximum(w @ h + b, 0.0)
        u = self.mu[0] @ h + self.mu[1]
        if rng is not None:
            log_std = np.clip(self.log_std[0] @ h + self.log_std[1], LOG_STD_MIN, LOG_STD_MAX)
            u = u + np.exp(log_std) * rng.standard_normal(u.shape, dtype=np.float32)
        return self.act_limit * np.tanh(u)
