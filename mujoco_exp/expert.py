"""``train-expert``: SAC on the true reward, resumable, with a training curve.

The run folder holds config.json, metrics.csv (the training curve: one row per evaluation),
checkpoint.pt (everything to resume), actor.pt (the latest actor alone, for ``demos``) and
actor_best.pt (the actor of the best deterministic evaluation so far: SAC on Hopper can
collapse for a few evaluations and recover, so the latest actor is not always the one to ship;
``demos`` evaluates it again on fresh episodes, so the selection does not inflate its returns).
Checkpoints are taken between episodes, so a resumed run continues exactly where the
checkpointed one was (the replay buffer is kept whole unless ``--checkpoint-buffer`` says
otherwise; a trimmed buffer is the one inexactness, and it is the run's documented choice).
"""

from __future__ import annotations

import io
import time

import numpy as np
import torch
from tqdm import tqdm

from mujoco_exp.config import ExpertConfig
from mujoco_exp.envs import evaluate
from mujoco_exp.nets import Actor, NumpyActor
from mujoco_exp.run_folder import RunDir, atomic_write_bytes, check_finite
from mujoco_exp.sac import UpdateInfo
from mujoco_exp.sac_agent import Learner
from toytree.errors import UserError


def save_actor(run: RunDir, learner: Learner, name: str = "actor.pt") -> None:
    buf = io.BytesIO()
    torch.save(
        {
            "env": learner.config.env,
            "hidden": learner.config.hidden,
            "obs_dim": learner.obs_dim,
            "act_dim": learner.act_dim,
            "act_limit": learner.act_limit,
            "total_steps": learner.total_steps,
            "seed": learner.config.seed,
            "actor": learner.sac.actor.state_dict(),
        },
        buf,
    )
    atomic_write_bytes(run.path / name, buf.getvalue())


def reached_target(config: ExpertConfig, best_return: float) -> bool:
    """Whether the best deterministic evaluation so far reached ``--stop-at-return`` (never
    when it is 0)."""
    return config.stop_at_return != 0 and best_return >= config.stop_at_return


def train_expert(
    config: ExpertConfig, reward: torch.nn.Module | None = None, kind: str = "expert"
) -> RunDir:
    """SAC on the true reward, or with every batch's rewards relabelled by a frozen ``reward``
    r(s) (``mujoco_exp.transfer``); evaluations always pay the true reward."""
    torch.set_num_threads(1)
    learner = Learner(config)  # checks the env before the run folder is touched
    run = RunDir(config.out, config, kind=kind, mutable=type(config).MUTABLE)
    actor_file = run.path / "actor.pt"
    rows = run.rows()
    if not run.checkpoint.exists() and (actor_file.exists() or rows):  # shipped or committed
        if actor_file.exists():
            steps = load_actor_file(str(actor_file))[0]["total_steps"]
        else:  # committed without its actors: its curve says how far it went
            steps = int(rows[-1]["step"]) if rows else 0
        best = max((float(row["det_return_mean"]) for row in rows), default=-np.inf)
        finished = steps >= config.steps or reached_target(config, best)
        if run.finished_without_checkpoint(f"a {kind} run of {steps} steps", finished):
            run.release()
            return run
    state = run.load("learner", learner.load_state_dict)  # a foreign one writes nothing
    elapsed, last_checkpoint, best_return = 0.0, 0, -np.inf
    if state is not None:
        elapsed, last_checkpoint = state["elapsed"], learner.total_steps
        best_return = state.get("best_return", -np.inf)  # older checkpoints did not keep it
    n_rows = len(run.rows())
    # Losses since the last curve row; checkpointed so a resumed row averages the same updates.
    losses: list[tuple[float, float]] = [] if state is None else state["losses"]

    def record(info: UpdateInfo) -> None:
        losses.append((float(info.loss_q), float(info.loss_pi)))

    def checkpoint() -> None:
        weights = sum(float(p.detach().sum()) for p in learner.sac.actor.parameters())
        check_finite({"actor weights": weights}, f"at step {learner.total_steps}")
        run.save(
            {
                "learner": learner.state_dict(),
                "elapsed": elapsed + time.time() - start,
                "losses": losses,
                "best_return": best_return,
            },
            n_rows,
        )
        save_actor(run, learner)

    start = last_checkpoint_time = time.time()
    bar = tqdm(
        total=config.steps,
        initial=learner.total_steps,
        desc=f"{kind} {config.env}",
        unit="step",
        smoothing=0.05,
        mininterval=5,
    )

    def relabelled_batch() -> dict[str, torch.Tensor]:
        batch = learner.uniform_batch()
        with torch.no_grad():
            batch["rew"] = reward(batch["obs"])  # r(s) of the state, as in the IRL loop
        return batch

    batch_fn = learner.uniform_batch if reward is None else relabelled_batch
    while learner.total_steps < config.steps and not reached_target(config, best_return):
        learner.run(1, batch_fn, record)
        bar.update(1)
        if learner.total_steps % config.eval_every == 0:
            loss_q, loss_pi = np.mean(losses, axis=0) if losses else (float("nan"),) * 2
            losses.clear()
            if learner.total_steps > config.random_steps:
                check_finite(
                    {"loss_q": loss_q, "loss_pi": loss_pi}, f"at step {learner.total_steps}"
                )
            ev = evaluate(
                learner.eval_env,
                learner.sac.act,
                config.seed,
                config.eval_episodes,
                learner.total_steps // config.eval_every,
            )
            recent = learner.finished_returns[-10:]
            run.append_row(
                {
                    "step": learner.total_steps,
                    "episodes": learner.episodes,
                    "wall_s": round(elapsed + time.time() - start, 1),
                    **ev,
                    "train_return_last10": float(np.mean(recent)) if recent else 0.0,
                    "loss_q": float(loss_q),
                    "loss_pi": float(loss_pi),
                    "alpha": learner.sac.alpha,
                }
            )
            n_rows += 1
            if ev["det_return_mean"] > best_return:
                best_return = ev["det_return_mean"]
                save_actor(run, learner, "actor_best.pt")
            bar.set_postfix(det=round(ev["det_return_mean"]), stoch=round(ev["stoch_return_mean"]))
        due = (
            learner.total_steps - last_checkpoint >= config.checkpoint_every
            or time.time() - last_checkpoint_time >= 60 * config.checkpoint_minutes
        )
        if due and learner.obs is None:  # between episodes, so a resume continues exactly
            checkpoint()
            last_checkpoint, last_checkpoint_time = learner.total_steps, time.time()
    bar.close()
    if last_checkpoint != learner.total_steps or state is None:
        checkpoint()
    run.release()
    return run


def load_actor_file(path: str) -> tuple[dict, NumpyActor]:
    """(saved dict: env id, dims, steps, seed; the actor as a numpy policy) of an ``actor.pt``
    written by ``train-expert``."""
    try:
        saved = torch.load(path, weights_only=False, map_location="cpu")
        actor = Actor(saved["obs_dim"], saved["act_dim"], saved["hidden"], saved["act_limit"])
        actor.load_state_dict(saved["actor"])
    except FileNotFoundError:
        raise UserError(f"expert actor {path} not found") from None
    except Exception as e:
        raise UserError(f"expert actor {path} is corrupt: {e}") from None
    return saved, NumpyActor(actor)
