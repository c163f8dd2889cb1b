"""Soft actor-critic with twin critics, with the EQB critic target on expert rows.

One readable ``update`` function (Spinning Up naming: q_pi_targ, logp_pi, ...). The critic
targets are ``toytree.recipes.bootstrapped_target``: Eq. 1 on learner rows, Eq. 4-6 (EQB) on
expert rows that have a next expert action, so ``toytree`` and ``mujoco_exp`` share one
implementation of the paper's equations.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import torch

from mujoco_exp.config import SACConfig
from mujoco_exp.nets import Actor, NumpyActor, TwinQ
from mujoco_exp.runs import UserError
from toytree.recipes import bootstrapped_target, eqb_mixing_weight


def resolve_device(name: str) -> torch.device:
    """``auto``: CUDA when present, else the CPU. Same code on both."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise UserError(f"--device {name}: no CUDA device here (use auto or cpu)")
    return torch.device(name)


@dataclass
class UpdateInfo:
    """Per-update diagnostics (detached scalars)."""

    loss_q: torch.Tensor
    loss_pi: torch.Tensor
    logp_pi: torch.Tensor
    eqb_weight: torch.Tensor | None = None  # mean expert-action weight 1 - w on EQB rows
    eqb_gap: torch.Tensor | None = None  # mean Q_m(s', a'_E) - Q_m(s', a~') on EQB rows


class SAC:
    def __init__(self, obs_dim: int, act_dim: int, act_limit: float, config: SACConfig,
                 alpha_expert: float = 1.0):
        self.device = resolve_device(config.device)
        torch.manual_seed(config.seed)
        self.actor = Actor(obs_dim, act_dim, config.hidden, act_limit).to(self.device)
        self.critic = TwinQ(obs_dim, act_dim, config.hidden).to(self.device)
        self.critic_targ = copy.deepcopy(self.critic).requires_grad_(False)
        fused = {"fused": True}
        self.pi_optimizer = torch.optim.Adam(self.actor.parameters(), lr=config.lr, **fused)
        self.q_optimizer = torch.optim.Adam(self.critic.parameters(), lr=config.lr, **fused)
        self.log_alpha = torch.tensor(float(np.log(config.alpha)), device=self.device,
                                      requires_grad=config.auto_alpha)
        self.alpha_optimizer = (torch.optim.Adam([self.log_alpha], lr=config.lr)
                                if config.auto_alpha else None)
        self.target_entropy = -float(act_dim)
        self.gamma, self.tau, self.alpha_expert = config.gamma, config.tau, alpha_expert
        self.numpy_actor = NumpyActor(self.actor) if self.device.type == "cpu" else None

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.exp())

    def act(self, obs: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
        """One action; deterministic when ``rng`` is None, else sampled with ``rng``'s noise."""
        if self.numpy_actor is not None:
            return self.numpy_actor(obs, rng)
        with torch.no_grad():
            o = torch.as_tensor(obs, dtype=torch.float32, device=self.device)[None]
            return self.actor(o, deterministic=rng is None)[0][0].cpu().numpy()

    def update(self, batch: dict[str, torch.Tensor]) -> UpdateInfo:
        """One SAC gradient step on a batch; the rows flagged ``use_eqb`` use EQB's target.

        Critic (Eq. 1, 2; Eq. 4-7 on expert rows), with a~' ~ pi(.|s') and Q_m the min over the
        two target critics (Eq. 5):
            y   = r + gamma (1 - d) (Q_m(s', a~') - alpha log pi(a~'|s'))               (Eq. 1)
            y_E = r + gamma (1 - d) alpha_E log(exp(Q_m(s', a'_E)/alpha_E)
                                                + exp(Q_m(s', a~')/alpha_E))         (Eq. 4, 6)
            L_Q = sum_i mean_batch (Q_i(s, a) - target)^2,  target = y_E on EQB rows, else y
        Actor (Eq. 3), reparameterised a~ = tanh(mu + std eps):
            L_pi = mean_batch (alpha log pi(a~|s) - min_i Q_i(s, a~))
        Temperature (optional): L_alpha = -log alpha * mean(log pi(a~|s) + target entropy).
        Targets: theta_targ <- (1 - tau) theta_targ + tau theta.

        ``batch`` holds obs, act, rew, next_obs, done (1 only on termination) and, for EQB,
        ``use_eqb`` (a boolean mask, True only on a leading block of rows) and ``next_act_expert``.
        """
        o, a = batch["obs"], batch["act"]
        alpha = self.log_alpha.detach().exp()
        backup, q_pi_targ, q_expert_targ, n_eqb = self.critic_target(batch)

        q = self.critic(o, a)
        loss_q = ((q - backup) ** 2).mean(1).sum()
        self.q_optimizer.zero_grad(set_to_none=True)
        loss_q.backward()
        self.q_optimizer.step()

        pi, logp_pi = self.actor(o)
        q_pi = self.critic(o, pi).min(0).values
        loss_pi = (alpha * logp_pi - q_pi).mean()
        self.pi_optimizer.zero_grad(set_to_none=True)
        # Gradients for the actor only: the critic's weight gradients are never computed.
        loss_pi.backward(inputs=list(self.actor.parameters()))
        self.pi_optimizer.step()

        if self.alpha_optimizer is not None:
            loss_alpha = -(self.log_alpha * (logp_pi.detach() + self.target_entropy)).mean()
            self.alpha_optimizer.zero_grad(set_to_none=True)
            loss_alpha.backward()
            self.alpha_optimizer.step()

        with torch.no_grad():
            targ, live = list(self.critic_targ.parameters()), list(self.critic.parameters())
            torch._foreach_lerp_(targ, live, self.tau)

        info = UpdateInfo(loss_q.detach(), loss_pi.detach(), logp_pi.detach().mean())
        if n_eqb:
            q_e, q_p = q_expert_targ[:n_eqb], q_pi_targ[:n_eqb]
            info.eqb_weight = (1 - eqb_mixing_weight(q_e, q_p, self.alpha_expert)).mean()
            info.eqb_gap = (q_e - q_p).mean()
        return info

    @torch.no_grad()
    def critic_target(self, batch: dict[str, torch.Tensor]
                      ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, int]:
        """(target, Q_m(s', a~'), Q_m(s', a'_E), number of EQB rows) of ``update``'s critic step.

        Q_m(s', a'_E) is evaluated on the EQB rows only; elsewhere it is filled with
        Q_m(s', a~') (ignored by ``bootstrapped_target``).
        """
        o2, r, d = batch["next_obs"], batch["rew"], batch["done"]
        use_eqb = batch.get("use_eqb")
        n_eqb = int(use_eqb.sum()) if use_eqb is not None else 0
        a2, logp_a2 = self.actor(o2)
        # One target-critic call evaluates Q_m at (s', a~') for all rows and at (s', a'_E)
        # for the EQB rows (they lead the batch).
        inputs = [a2, batch["next_act_expert"][:n_eqb]] if n_eqb else [a2]
        q_targ = self.critic_targ(torch.cat([o2, o2[:n_eqb]]), torch.cat(inputs)).min(0).values
        q_pi_targ = q_targ[: len(o2)]
        q_expert_targ = torch.cat([q_targ[len(o2):], q_pi_targ[n_eqb:]])
        mask = use_eqb if use_eqb is not None else torch.zeros_like(d, dtype=torch.bool)
        backup = bootstrapped_target(r, d, q_pi_targ, logp_a2, q_expert_targ, mask, self.gamma,
                                     self.log_alpha.exp(), self.alpha_expert)
        return backup, q_pi_targ, q_expert_targ, n_eqb

    def state_dict(self) -> dict:
        return {
            "actor": self.actor.state_dict(), "critic": self.critic.state_dict(),
            "critic_targ": self.critic_targ.state_dict(),
            "pi_optimizer": self.pi_optimizer.state_dict(),
            "q_optimizer": self.q_optimizer.state_dict(),
            "log_alpha": self.log_alpha.detach().clone(),
            "alpha_optimizer": self.alpha_optimizer.state_dict() if self.alpha_optimizer else None,
        }

    def load_state_dict(self, state: dict) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_targ.load_state_dict(state["critic_targ"])
        self.pi_optimizer.load_state_dict(state["pi_optimizer"])
        self.q_optimizer.load_state_dict(state["q_optimizer"])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        if self.alpha_optimizer is not None:
            self.alpha_optimizer.load_state_dict(state["alpha_optimizer"])
