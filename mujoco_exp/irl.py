"""The IRL outer loop (Algorithm 1 with f-IRL's schedule), with ERB and EQB.

One iteration:
1. ``sac_steps`` SAC environment steps on the learned reward; every SAC batch is an ERB batch
   (``toytree.recipes.erb_batch``: expert fraction 0 for ``none``) whose rewards, expert rows
   included, are relabelled with the current r(s); with ``erb+eqb`` the expert rows that have
   a next expert action use EQB's target (Eq. 4-7) at entropy weight alpha_E; ``sqil`` pays
   1 on expert rows and 0 on learner rows instead of r(s), and never updates r(s);
2. ``learner_episodes`` fresh stochastic trajectories of exactly ``horizon`` states;
3. one full-batch step on r(s): MaxEntIRL's loss, or f-IRL's after fitting the discriminator;
4. evaluation on the true reward, one metrics.csv row, one checkpoint.
SAC, its replay buffer, r(s) and the discriminator persist across iterations.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from mujoco_exp.config import IRLConfig
from mujoco_exp.demos import MINARI_PREFIX, expert_transitions, load_demos
from mujoco_exp.envs import STREAM_LEARNER, episode_seed, evaluate, fixed_horizon_states
from mujoco_exp.expert import save_actor
from mujoco_exp.guards import check_q_bound, q_bound
from mujoco_exp.integrity import content_hash
from mujoco_exp.nets import RewardNet
from mujoco_exp.objectives import (
    f_divergence_loss,
    make_discriminator,
    maxentirl_loss,
    train_discriminator,
)
from mujoco_exp.run_folder import Diverged, RunDir, atomic_write_bytes, check_finite
from mujoco_exp.sac import ROW_STATS, UpdateInfo
from mujoco_exp.sac_agent import Learner
from mujoco_exp.snapshots import is_snapshot_iteration, save_snapshot
from toytree.errors import UserError
from toytree.recipes import erb_batch, first_rows, linear_schedule, sqil_reward

STREAM_IRL = 7


def expert_trajectories(demos: dict[str, np.ndarray], horizon: int) -> np.ndarray:
    """(episodes, horizon, obs_dim) expert states, an early end padded with its last state."""
    trajs = []
    for ep in np.unique(demos["episode"]):
        rows = demos["episode"] == ep
        states = np.concatenate([demos["obs"][rows], demos["next_obs"][rows][-1:]])[:horizon]
        pad = np.repeat(states[-1:], horizon - len(states), axis=0)
        trajs.append(np.concatenate([states, pad]))
    return np.stack(trajs).astype(np.float32)


def row_means(sums: list[float]) -> dict[str, float]:
    """metrics.csv's per-row diagnostics: each ``ROW_STATS`` sum over an iteration's updates
    divided by its row count (NaN where a group had no rows: expert rows without ERB, EQB rows
    without EQB)."""
    totals = dict(zip(ROW_STATS, sums, strict=True))
    means = {}
    for name, value in totals.items():
        group = name.split("_")[0]
        if not name.endswith("_rows"):
            rows = totals[f"{group}_rows"]
            means[name] = value / rows if rows else float("nan")
    return means


class IRLRun:
    def __init__(self, config: IRLConfig):
        self.config = config
        self.recipe = config.recipe
        self.learner = Learner(config)
        limit = self.learner.env.spec.max_episode_steps
        if limit is not None and config.horizon > limit:
            raise UserError(f"--horizon {config.horizon} exceeds {config.env}'s limit {limit}")
        demos = load_demos(config.demos, config.env, config.expert_episodes)
        self.expert = expert_transitions(demos)
        device = self.learner.sac.device
        self.expert_trajs = torch.as_tensor(
            expert_trajectories(demos, config.horizon), device=device
        )
        obs_dim = self.learner.obs_dim
        self.reward = RewardNet(
            obs_dim, config.reward_hidden, config.reward_clamp, config.reward_net
        ).to(device)
        self.reward_optimizer = torch.optim.Adam(
            self.reward.parameters(), lr=config.reward_lr, weight_decay=config.reward_weight_decay
        )
        self.disc = self.disc_optimizer = None
        if config.objective != "maxentirl":
            self.disc = make_discriminator(config.disc_net, obs_dim, config.disc_blocks)
            self.disc = self.disc.to(device)
            self.disc_optimizer = torch.optim.Adam(
                self.disc.parameters(), lr=config.disc_lr, weight_decay=1e-4
            )
        self.rng = np.random.default_rng([config.seed, STREAM_IRL])
        self.iteration = 0

    @property
    def fraction(self) -> float:
        """The expert fraction of this iteration's ERB batches (its schedule, if it decays)."""
        config = self.config
        return linear_schedule(  # constant without a decay (always, for ``none``)
            self.recipe.batch_fraction,
            config.expert_fraction_final,
            self.iteration,
            config.expert_fraction_decay,
        )

    def sac_batch(self) -> dict[str, torch.Tensor]:
        """An ERB batch (Algorithm 1: B_E u B_P, expert rows first) with every reward relabelled
        by r(s), or by SQIL's 1 and 0; the EQB rows flagged, and the actor variants' fields."""
        learner, config, recipe = self.learner, self.config, self.recipe
        rows = erb_batch(
            self.expert,
            learner.buffer.data,
            config.batch_size,
            self.fraction,
            learner.rng,
            learner_size=learner.buffer.size,
        )
        batch = learner.to_torch(rows)
        is_expert = batch["is_expert"]
        with torch.no_grad():
            if recipe.bootstrap == "sqil":
                batch["rew"] = sqil_reward(is_expert)
            else:
                batch["rew"] = self.reward(batch["obs"])
        has_next_action = batch.pop("has_next_action")
        if recipe.eqb and not recipe.eqb_without_next_action:
            use_eqb = is_expert & has_next_action
            if config.eqb_anneal:
                share = linear_schedule(1.0, 0.0, self.iteration, config.eqb_anneal)
                use_eqb = first_rows(use_eqb, share)
            batch["use_eqb"] = use_eqb
        if config.actor_rows == "learner":
            batch["actor_rows"] = ~is_expert
        if config.actor_alpha_expert:
            alpha = learner.sac.log_alpha.detach().exp()
            batch["actor_alpha"] = torch.where(is_expert, recipe.alpha_expert, alpha)
        return batch

    def iterate(self) -> dict[str, float]:
        """One IRL iteration; returns its metrics row."""
        config, learner = self.config, self.learner
        start = time.time()
        losses = torch.zeros(2, dtype=torch.float64)
        stats = torch.zeros(len(ROW_STATS), dtype=torch.float64)
        n_updates = 0

        def record(info: UpdateInfo) -> None:
            nonlocal n_updates, losses, stats
            n_updates += 1
            losses += torch.stack([info.loss_q, info.loss_pi]).double().cpu()
            stats += info.stats.double().cpu()

        learner.obs = None  # each iteration's SAC phase starts with a fresh episode, as f-IRL
        learner.run(config.sac_steps, self.sac_batch, record)
        sac_time = time.time() - start

        policy_rng = np.random.default_rng([config.seed, STREAM_LEARNER, self.iteration])
        trajs, returns = zip(
            *(
                fixed_horizon_states(
                    learner.eval_env,
                    lambda o: learner.sac.act(o, policy_rng),
                    episode_seed(config.seed, STREAM_LEARNER, self.iteration * 1000 + k),
                    config.horizon,
                )
                for k in range(config.learner_episodes)
            ),
            strict=True,
        )
        learner_trajs = torch.as_tensor(np.stack(trajs), device=learner.sac.device)
        reward_loss, disc_loss, reward_means = self.update_reward(learner_trajs)

        ev = evaluate(
            learner.eval_env, learner.sac.act, config.seed, config.eval_episodes, self.iteration
        )
        self.iteration += 1
        loss_q, loss_pi = (losses / max(n_updates, 1)).tolist()
        row = {
            "iteration": self.iteration,
            "env_steps": learner.total_steps,
            **ev,
            "learner_return_mean": float(np.mean(returns)),
            "reward_loss": reward_loss,
            "disc_loss": disc_loss,
            "loss_q": loss_q,
            "loss_pi": loss_pi,
            **row_means(stats.tolist()),
            **reward_means,
            "alpha": learner.sac.alpha,
            "sac_s": round(sac_time, 2),
            "iteration_s": round(time.time() - start, 2),
        }
        check_finite(
            {k: row[k] for k in ("reward_loss", "loss_q", "loss_pi", "det_return_mean")},
            f"in iteration {self.iteration}",
        )
        check_q_bound(
            row,
            q_bound(config, learner.act_dim, learner.act_limit, learner.sac.alpha),
            f"in iteration {self.iteration}",
        )
        return row

    def update_reward(self, learner_trajs: torch.Tensor) -> tuple[float, float, dict[str, float]]:
        """One full-batch gradient step on r(s) (none with ``freeze_reward`` or SQIL); returns the
        reward loss, the discriminator loss and r's means on expert and learner states (before
        the step)."""
        config = self.config
        n, horizon, obs_dim = learner_trajs.shape
        disc_loss = float("nan")
        r_learner = self.reward(learner_trajs.reshape(-1, obs_dim))
        r_expert = self.reward(self.expert_trajs.reshape(-1, obs_dim))
        means = {
            "reward_expert_mean": float(r_expert.detach().mean()),
            "reward_learner_mean": float(r_learner.detach().mean()),
        }
        if self.disc is None:
            loss = maxentirl_loss(r_learner, r_expert, horizon)
        else:
            disc_loss = train_discriminator(
                self.disc,
                self.disc_optimizer,
                self.expert_trajs.reshape(-1, obs_dim),
                learner_trajs.reshape(-1, obs_dim),
                config.disc_steps,
                config.disc_batch,
                self.rng,
            )
            # f-IRL adds as many expert trajectories (resampled) as learner ones to the loss.
            picks = self.rng.integers(0, len(self.expert_trajs), n)
            states = torch.cat([learner_trajs, self.expert_trajs[picks]])
            with torch.no_grad():
                logits = self.disc(states.reshape(-1, obs_dim)).reshape(len(states), horizon)
            rewards = self.reward(states.reshape(-1, obs_dim)).reshape(len(states), horizon)
            loss = f_divergence_loss(config.objective, logits, rewards)
        if not config.freeze_reward and config.bootstrap != "sqil":
            self.reward_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.reward_optimizer.step()
        return float(loss.detach()), disc_loss, means

    def save_reward_snapshot(self, run_path: Path) -> None:
        """r(s) as it is now, after ``self.iteration`` reward updates, if the schedule says so
        (never for SQIL, whose r(s) is never used)."""
        config = self.config
        if config.bootstrap != "sqil" and is_snapshot_iteration(
            self.iteration, config.reward_snapshot_every, config.iterations
        ):
            meta = {
                "env": config.env,
                "obs_dim": self.learner.obs_dim,
                "hidden": config.reward_hidden,
                "clamp": config.reward_clamp,
                "structure": config.reward_net,
                "objective": config.objective,
                "bootstrap": config.bootstrap,
                "seed": config.seed,
                "config": {"kind": "irl", **dataclasses.asdict(config)},
            }
            save_snapshot(run_path, self.reward, meta, self.iteration)

    def state_dict(self) -> dict:
        return {
            "learner": self.learner.state_dict(),
            "reward": self.reward.state_dict(),
            "reward_optimizer": self.reward_optimizer.state_dict(),
            "disc": self.disc.state_dict() if self.disc else None,
            "disc_optimizer": self.disc_optimizer.state_dict() if self.disc else None,
            "rng": self.rng.bit_generator.state,
            "iteration": self.iteration,
        }

    def load_state_dict(self, state: dict) -> None:
        self.learner.load_state_dict(state["learner"])
        self.reward.load_state_dict(state["reward"])
        self.reward_optimizer.load_state_dict(state["reward_optimizer"])
        if self.disc is not None:
            self.disc.load_state_dict(state["disc"])
            self.disc_optimizer.load_state_dict(state["disc_optimizer"])
        self.rng.bit_generator.state = state["rng"]
        self.iteration = state["iteration"]


def run_irl(config: IRLConfig, progress: bool = True) -> RunDir:
    """Run (or resume) an IRL run folder until ``config.iterations`` iterations are done.

    The folder's identity holds the content hash of the demos the run trains on (its first
    ``expert_episodes`` episodes), so demos re-recorded at the same path are refused on resume;
    the folder is locked against a second writer while the run goes on."""
    torch.set_num_threads(1)
    irl = IRLRun(config)  # checks env and demos before the run folder is touched
    demos = load_demos(config.demos, config.env, config.expert_episodes)
    # The snapshot schedule changes no result: runs made before it existed resume under it.
    run = RunDir(
        config.out,
        config,
        kind="irl",
        mutable=("iterations", "reward_snapshot_every"),
        inputs={"demos_sha256": content_hash(demos)},
    )
    try:
        _run_in(run, irl, progress)
    finally:
        run.release()
    return run


def _run_in(run: RunDir, irl: IRLRun, progress: bool) -> None:
    config = irl.config
    done = len(run.rows())
    if run.finished_without_checkpoint(
        f"{done} iterations" if done else None, finished=done >= config.iterations
    ):
        return
    # A corrupt or foreign checkpoint stops here, before anything is written.
    state = run.load("irl", irl.load_state_dict)
    if state is not None:
        save_actor(run, irl.learner)  # the actor of the checkpoint's last row, as it was
    else:
        irl.save_reward_snapshot(run.path)  # the initialisation
    # The run keeps its expert's metadata, so a report needs no path to the demo file (the
    # config's path is relative to wherever the run was started).
    if not (run.path / "demos.json").exists():
        meta = Path(config.demos).with_suffix(".json")
        if config.demos.startswith(MINARI_PREFIX):
            from mujoco_exp.minari_io import minari_metadata

            text = json.dumps(minari_metadata(config.demos[len(MINARI_PREFIX) :]), indent=2)
            atomic_write_bytes(run.path / "demos.json", text.encode())
        elif meta.is_file():
            atomic_write_bytes(run.path / "demos.json", meta.read_bytes())
    desc = f"{config.env} {config.objective} {config.bootstrap} s{config.seed}"
    with tqdm(
        total=config.iterations, initial=irl.iteration, desc=desc, unit="it", disable=not progress
    ) as bar:
        while irl.iteration < config.iterations:
            try:
                row = irl.iterate()
            except Diverged as e:
                run.mark_stopped(len(run.rows()), str(e))
                raise
            run.append_row(row)  # first: a header it cannot follow leaves nothing written
            irl.save_reward_snapshot(run.path)
            # The evaluated actor, in train-expert's format, so that posture and demos read an
            # IRL run's policy without its (large, uncommitted) checkpoint.
            save_actor(run, irl.learner)
            run.save({"irl": irl.state_dict()}, n_rows=irl.iteration)
            run.stopped_file.unlink(missing_ok=True)  # a stop that no longer holds
            bar.update(1)
            bar.set_postfix(
                det=round(row["det_return_mean"]), stoch=round(row["stoch_return_mean"])
            )
