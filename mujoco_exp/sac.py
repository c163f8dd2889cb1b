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
from toytree.errors import UserError
from toytree.recipes import bootstrapped_target, eqb_mixing_weight, expert_row_value


def resolve_device(name: str) -> torch.device:
    """``auto``: CUDA when present, else the CPU. Same code on both."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise UserError(f"--device {name}: no CUDA device here (use auto or cpu)")
    return torch.device(name)


# Per-row sums behind UpdateInfo.stats, for expert rows (E), learner rows (L) and EQB rows:
# each ``*_rows`` entry counts the rows, so a sum over updates divided by it is a row mean.
ROW_STATS = (
    "expert_rows",
    "expert_td2",
    "expert_q",
    "expert_target",
    "expert_logp_next",
    "learner_rows",
    "learner_td2",
    "learner_q",
    "learner_target",
    "learner_logp_next",
    "eqb_rows",
    "eqb_expert_weight",
    "eqb_q_gap",
    "eqb_bonus",
)


@dataclass
class UpdateInfo:
    """Per-update diagnostics (detached)."""

    loss_q: torch.Tensor
    loss_pi: torch.Tensor
    logp_pi: torch.Tensor
    stats: torch.Tensor | None = None  # ROW_STATS, when the batch flags its expert rows


@dataclass
class CriticTarget:
    """The critic's target and the quantities behind it, per row (``SAC.critic_target``)."""

    backup: torch.Tensor  # y on learner rows (Eq. 1), y_E on EQB rows (Eq. 4)
    q_pi_targ: torch.Tensor  # Q_m(s', a~')
    logp_a2: torch.Tensor  # log pi(a~'|s')
    q_expert_targ: torch.Tensor  # Q_m(s', a'_E) on EQB rows, Q_m(s', a~') elsewhere
    use_eqb: torch.Tensor  # boolean mask of the EQB rows
    v_expert: torch.Tensor  # the value in y_E (V_EQB of Eq. 6, or an ablation), every row


class SAC:
    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        act_limit: float,
        config: SACConfig,
    ):
        self.device = resolve_device(config.device)
        torch.manual_seed(config.seed)
        self.actor = Actor(obs_dim, act_dim, config.hidden, act_limit).to(self.device)
        self.critic = TwinQ(obs_dim, act_dim, config.hidden).to(self.device)
        self.critic_targ = copy.deepcopy(self.critic).requires_grad_(False)
        fused = {"fused": True}
        self.pi_optimizer = torch.optim.Adam(self.actor.parameters(), lr=config.lr, **fused)
        self.q_optimizer = torch.optim.Adam(self.critic.parameters(), lr=config.lr, **fused)
        self.log_alpha = torch.tensor(
            float(np.log(config.alpha)), device=self.device, requires_grad=config.auto_alpha
        )
        self.alpha_optimizer = (
            torch.optim.Adam([self.log_alpha], lr=config.lr) if config.auto_alpha else None
        )
        self.target_entropy = -float(act_dim)
        self.gamma, self.tau = config.gamma, config.tau
        self.recipe = config.recipe  # EQB's alpha_E and value on expert rows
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
        (with ``actor_rows`` the mean is over those rows; with ``actor_alpha`` alpha is per row)
        Temperature (optional): L_alpha = -log alpha * mean(log pi(a~|s) + target entropy).
        Targets: theta_targ <- (1 - tau) theta_targ + tau theta.

        ``batch`` holds obs, act, rew, next_obs, done (1 only on termination) and, for EQB,
        ``use_eqb`` (a boolean mask, anywhere in the batch) and ``next_act_expert``. With
        ``is_expert`` (a boolean mask) the update also returns ``ROW_STATS``.
        """
        o, a = batch["obs"], batch["act"]
        alpha = self.log_alpha.detach().exp()
        target = self.critic_target(batch)

        q = self.critic(o, a)
        td2 = (q - target.backup) ** 2
        loss_q = td2.mean(1).sum()
        self.q_optimizer.zero_grad(set_to_none=True)
        loss_q.backward()
        self.q_optimizer.step()

        pi, logp_pi = self.actor(o)
        q_pi = self.critic(o, pi).min(0).values
        # Variants (IRLConfig): a per-row entropy weight (``actor_alpha``) and the rows the
        # loss averages over (``actor_rows``, a boolean mask); SAC's loss without either.
        loss_pi_rows = batch.get("actor_alpha", alpha) * logp_pi - q_pi
        actor_rows = batch.get("actor_rows")
        loss_pi = (loss_pi_rows if actor_rows is None else loss_pi_rows[actor_rows]).mean()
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
        if "is_expert" in batch:
            info.stats = self.row_stats(
                batch["is_expert"], td2.detach().mean(0), q.detach().mean(0), target
            )
        return info

    @torch.no_grad()
    def row_stats(
        self, is_expert: torch.Tensor, td2: torch.Tensor, q: torch.Tensor, target: CriticTarget
    ) -> torch.Tensor:
        """``ROW_STATS`` of one update: row counts and per-row sums (no host sync)."""
        per_row = torch.stack([torch.ones_like(q), td2, q, target.backup, target.logp_a2])
        expert = is_expert.to(q.dtype)
        eqb = target.use_eqb.to(q.dtype)
        q_e, q_p = target.q_expert_targ, target.q_pi_targ
        weight = 1 - eqb_mixing_weight(q_e, q_p, self.recipe.alpha_expert)
        bonus = target.v_expert - q_e.maximum(q_p)
        eqb_part = torch.stack([torch.ones_like(q), weight, q_e - q_p, bonus]) @ eqb
        return torch.cat([per_row @ expert, per_row @ (1 - expert), eqb_part])

    @torch.no_grad()
    def critic_target(self, batch: dict[str, torch.Tensor]) -> CriticTarget:
        """``update``'s critic target, with the quantities behind it.

        Q_m(s', a'_E) is evaluated on the EQB rows only, wherever they sit in the batch;
        elsewhere it is filled with Q_m(s', a~') (ignored by ``bootstrapped_target``).
        """
        o2, r, d = batch["next_obs"], batch["rew"], batch["done"]
        use_eqb = batch.get("use_eqb")
        if use_eqb is None:
            use_eqb = torch.zeros_like(d, dtype=torch.bool)
        a2, logp_a2 = self.actor(o2)
        eqb_rows = use_eqb.nonzero().squeeze(1)
        # One target-critic call evaluates Q_m at (s', a~') for all rows and at (s', a'_E)
        # for the EQB rows.
        a2_expert = batch["next_act_expert"][eqb_rows] if len(eqb_rows) else a2[:0]
        q_targ = (
            self.critic_targ(torch.cat([o2, o2[eqb_rows]]), torch.cat([a2, a2_expert]))
            .min(0)
            .values
        )
        q_pi_targ = q_targ[: len(o2)]
        q_expert_targ = q_pi_targ.index_put((eqb_rows,), q_targ[len(o2) :])
        logp_expert = None
        recipe = self.recipe
        if recipe.eqb_value == "entropy-kept":
            logp_expert = logp_a2.index_put(
                (eqb_rows,), self.actor.log_prob(o2[eqb_rows], a2_expert)
            )
        alpha = self.log_alpha.exp()
        backup = bootstrapped_target(
            r,
            d,
            q_pi_targ,
            logp_a2,
            q_expert_targ,
            use_eqb,
            self.gamma,
            alpha,
            recipe.alpha_expert,
            recipe.eqb_value,
            logp_expert,
        )
        # Recomputed for the diagnostics only (y_E hides V where d = 1).
        v_expert = expert_row_value(
            recipe.eqb_value,
            q_expert_targ,
            q_pi_targ,
            logp_a2,
            alpha,
            recipe.alpha_expert,
            logp_expert,
        )
        return CriticTarget(backup, q_pi_targ, logp_a2, q_expert_targ, use_eqb, v_expert)

    def state_dict(self) -> dict:
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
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
