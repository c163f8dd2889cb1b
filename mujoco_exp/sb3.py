"""ERB and EQB for Stable-Baselines3's SAC (pinned 2.7.1): ``ERBSAC``.

    from mujoco_exp.sb3 import ERBSAC
    model = ERBSAC("MlpPolicy", "InvertedDoublePendulum-v5",
                   expert="experts/InvertedDoublePendulum-v5/demos.npz",
                   expert_fraction=0.5, eqb=True, alpha_expert=1.0)
    model.learn(50_000)
    model.save("erbsac.zip")
    model = ERBSAC.load("erbsac.zip", env=env)   # the expert rows come back with it

Only the batch and the critic target differ from SB3's SAC:
- ERB: every batch is ``toytree.recipes.erb_split``'s exact share of expert rows (drawn
  uniformly with replacement from the demonstrations), then replay rows, same total size;
- EQB (``eqb=True``): on the expert rows that have a next expert action a'_E the target is
  y_E (Eq. 4, V_EQB of Eq. 6 at weight ``alpha_expert``), elsewhere SAC's y (Eq. 1), both from
  ``toytree.recipes.bootstrapped_target`` with SB3's ``ent_coef`` as alpha.
The three knobs make ``model.recipe``, a ``toytree.bootstrapping.Bootstrapping`` (checked as
the toy's and the IRL loop's are; ``erb+eqb`` or ``erb``).
The rest of ``train`` (temperature, critic and actor steps, polyak updates, logging) is SB3's.

Expert rows carry the rewards stored in the demonstrations (the true reward: RL from
demonstrations). Their actions are scaled to [-1, 1] as SB3 stores actions in its buffer.

Saving. The expert rows are saved inside the model's zip (``expert_rows.pth``, one more
state dict beside the policy's), so ``ERBSAC.load(path, env=...)`` restores a model that
trains exactly as before; ``model.set_expert(other)`` swaps them afterwards.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

from mujoco_exp.demos import expert_transitions, read_demos
from mujoco_exp.demos_file import check_demos
from toytree.bootstrapping import Bootstrapping
from toytree.recipes import bootstrapped_target, erb_split

EXPERT_FIELDS = ("obs", "act", "rew", "next_obs", "done", "next_act_expert", "has_next_action")


class ExpertRows:
    """The expert transitions, on the host as numpy like SB3's replay buffer. It has
    ``state_dict``/``load_state_dict`` so that SB3's save and load carry it like a network."""

    def __init__(self, data: dict[str, np.ndarray] | None = None):
        self.data = data or {}

    def __len__(self) -> int:
        return len(self.data["obs"]) if self.data else 0

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in self.data.items()}

    def load_state_dict(self, state: dict[str, torch.Tensor], strict: bool = True) -> None:
        if strict and set(state) != set(EXPERT_FIELDS):
            raise ValueError(f"expert rows hold {sorted(state)}, expected {EXPERT_FIELDS}")
        self.data = {k: v.cpu().numpy() for k, v in state.items()}


class ERBSamples(NamedTuple):
    """An ERB batch: expert rows first, then replay rows."""

    data: ReplayBufferSamples
    next_expert_actions: torch.Tensor  # a'_E, scaled; zeros on replay rows
    is_expert: torch.Tensor  # bool (batch,)
    use_eqb: torch.Tensor  # bool (batch,): EQB's target on these rows


class ERBSAC(SAC):
    """SB3's SAC with ERB and EQB; every other argument is SAC's (``**sac_kwargs``)."""

    def __init__(
        self,
        policy: Any,
        env: Any,
        expert: dict[str, np.ndarray] | str | Path | None = None,
        expert_fraction: float = 0.5,
        eqb: bool = True,
        alpha_expert: float = 1.0,
        _init_setup_model: bool = True,
        **sac_kwargs: Any,
    ):
        # Checked before SB3 builds anything, as every learner's (toytree.bootstrapping).
        recipe = Bootstrapping("erb+eqb" if eqb else "erb", expert_fraction, alpha_expert)
        super().__init__(policy, env, _init_setup_model=False, **sac_kwargs)
        self.recipe = recipe
        if _init_setup_model:
            if expert is None:
                raise ValueError("ERBSAC needs expert transitions (a demos dict or .npz path)")
            self._setup_model()
            self.set_expert(expert)
        # Without setup (SB3's load), the rows come from the saved zip.

    def _setup_model(self) -> None:
        if self.n_steps > 1:
            raise ValueError("ERBSAC's expert rows are 1-step transitions: use n_steps=1")
        if not isinstance(self.observation_space, spaces.Box):
            raise ValueError("ERBSAC needs a Box observation space (flat demos)")
        super()._setup_model()
        self.expert_rows = ExpertRows()

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, variables = super()._get_torch_save_params()
        return [*state_dicts, "expert_rows"], variables

    def set_expert(self, expert: dict[str, np.ndarray] | str | Path) -> None:
        """Use these demonstrations (``mujoco_exp.demos_file``'s schema, a dict or a file path,
        ``minari:NAME`` too), checked against the env's spaces."""
        name = str(expert) if not isinstance(expert, dict) else "given as a dict"
        demos = read_demos(str(expert)) if not isinstance(expert, dict) else expert
        space = self.action_space
        env_id = getattr(getattr(self.env, "envs", [None])[0], "spec", None)
        check_demos(
            demos,
            name,
            env_id.id if env_id is not None else "the env",
            self.observation_space.shape[0],
            space.low,
            space.high,
        )
        rows = expert_transitions(demos)
        rows["rew"] = demos["rewards"].astype(np.float32)
        for key in ("act", "next_act_expert"):
            rows[key] = self.policy.scale_action(rows[key]).astype(np.float32)
        self.expert_rows = ExpertRows(rows)

    def sample_batch(self, batch_size: int) -> ERBSamples:
        """``erb_split``'s expert rows, then replay rows from SB3's buffer."""
        n_expert, n_learner = erb_split(batch_size, self.recipe.expert_fraction)
        if n_expert and not len(self.expert_rows):
            raise ValueError("no expert rows: call set_expert first")
        replay = self.replay_buffer.sample(n_learner, env=self._vec_normalize_env)
        # The global numpy RNG, as SB3's buffer, so ``seed=`` fixes both draws.
        idx = np.random.randint(0, max(len(self.expert_rows), 1), size=n_expert)
        rows = {k: v[idx] for k, v in self.expert_rows.data.items()}
        obs, next_obs, rew = rows["obs"], rows["next_obs"], rows["rew"]
        if self._vec_normalize_env is not None:
            obs = self._vec_normalize_env.normalize_obs(obs)
            next_obs = self._vec_normalize_env.normalize_obs(next_obs)
            rew = self._vec_normalize_env.normalize_reward(rew)

        def rows_then(expert: np.ndarray, learner: torch.Tensor) -> torch.Tensor:
            head = torch.as_tensor(expert, dtype=learner.dtype, device=learner.device)
            return torch.cat([head.reshape(-1, *learner.shape[1:]), learner])

        data = ReplayBufferSamples(
            observations=rows_then(obs, replay.observations),
            actions=rows_then(rows["act"], replay.actions),
            next_observations=rows_then(next_obs, replay.next_observations),
            dones=rows_then(rows["done"], replay.dones),
            rewards=rows_then(rew, replay.rewards),
        )
        next_expert_actions = rows_then(rows["next_act_expert"], torch.zeros_like(replay.actions))
        is_expert = torch.arange(batch_size, device=self.device) < n_expert
        has_next = rows_then(rows["has_next_action"], torch.zeros(n_learner, dtype=torch.bool))
        use_eqb = is_expert & has_next.to(self.device)
        if not self.recipe.eqb:
            use_eqb = torch.zeros_like(use_eqb)
        return ERBSamples(data, next_expert_actions, is_expert, use_eqb)

    @torch.no_grad()
    def td_target(self, batch: ERBSamples, ent_coef: torch.Tensor) -> torch.Tensor:
        """The critic target, shape (batch, 1): Eq. 1 on every row but the EQB rows, Eq. 4
        there. Q_m(s', a'_E) is evaluated on the EQB rows only, in the same target-critic call
        as Q_m(s', a~') (``mujoco_exp.sac.SAC.critic_target`` does the same)."""
        data = batch.data
        o2 = data.next_observations
        a2, logp_a2 = self.actor.action_log_prob(o2)
        rows = batch.use_eqb.nonzero().squeeze(1)
        q_all = torch.cat(
            self.critic_target(
                torch.cat([o2, o2[rows]]), torch.cat([a2, batch.next_expert_actions[rows]])
            ),
            dim=1,
        )
        q_targ = q_all.min(dim=1).values
        q_pi_targ = q_targ[: len(o2)]
        q_expert_targ = q_pi_targ.index_put((rows,), q_targ[len(o2) :])
        y = bootstrapped_target(
            data.rewards.squeeze(1),
            data.dones.squeeze(1),
            q_pi_targ,
            logp_a2,
            q_expert_targ,
            batch.use_eqb,
            self.gamma,
            ent_coef,
            self.recipe.alpha_expert,
        )
        return y.unsqueeze(1)

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """SB3's SAC update loop, with ``sample_batch`` and ``td_target`` in it."""
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)
        logs: dict[str, list[float]] = {
            "ent_coef": [],
            "ent_coef_loss": [],
            "actor": [],
            "critic": [],
        }
        for step in range(gradient_steps):
            batch = self.sample_batch(batch_size)
            obs = batch.data.observations
            if self.use_sde:
                self.actor.reset_noise()
            actions_pi, log_prob = self.actor.action_log_prob(obs)
            log_prob = log_prob.reshape(-1, 1)
            ent_coef = self._temperature_step(log_prob, logs)

            target = self.td_target(batch, ent_coef)
            q_values = self.critic(obs, batch.data.actions)
            critic_loss = 0.5 * sum(F.mse_loss(q, target) for q in q_values)
            logs["critic"].append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            q_pi = torch.cat(self.critic(obs, actions_pi), dim=1).min(dim=1, keepdim=True).values
            actor_loss = (ent_coef * log_prob - q_pi).mean()
            logs["actor"].append(actor_loss.item())
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()

            if step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", np.mean(logs["ent_coef"]))
        self.logger.record("train/actor_loss", np.mean(logs["actor"]))
        self.logger.record("train/critic_loss", np.mean(logs["critic"]))
        if logs["ent_coef_loss"]:
            self.logger.record("train/ent_coef_loss", np.mean(logs["ent_coef_loss"]))

    def _temperature_step(
        self, log_prob: torch.Tensor, logs: dict[str, list[float]]
    ) -> torch.Tensor:
        """This step's entropy coefficient (before its own update, as SB3), and with
        ``ent_coef="auto"`` one Adam step on log alpha towards the target entropy."""
        if self.ent_coef_optimizer is None or self.log_ent_coef is None:
            logs["ent_coef"].append(self.ent_coef_tensor.item())
            return self.ent_coef_tensor
        ent_coef = self.log_ent_coef.detach().exp()
        loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
        logs["ent_coef"].append(ent_coef.item())
        logs["ent_coef_loss"].append(loss.item())
        self.ent_coef_optimizer.zero_grad()
        loss.backward()
        self.ent_coef_optimizer.step()
        return ent_coef
