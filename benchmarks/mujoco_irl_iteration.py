"""Wall time of one IRL iteration (f-IRL settings, maxentirl, erb+eqb), by phase.

Runs real iterations of ``mujoco_exp.irl.IRLRun`` and times: the SAC phase (5000 env steps,
5000 updates) split into updates, batch building (ERB sampling + reward relabelling) and
acting + simulation; the 10 learner trajectories; the reward step; the evaluation. A weak
learner falls early, so its trajectories and evaluation episodes take fewer env steps than a
good one's: the script also prints the iteration time extrapolated to trajectories that run
all 1000 steps (10k rollout steps), from the measured cost per rollout step.

    python benchmarks/mujoco_irl_iteration.py [--env Hopper-v5] [--demos experts/ENV/demos.npz]
                                              [--iterations 1] [--eval-episodes 20]
                                              [--objective maxentirl]

Hopper-v5 uses f-IRL's 4 demonstration episodes and the other tasks its 16, as the studies do.

With ``--objective js`` (or fkl, rkl) the reward step is f-IRL's: the discriminator's steps
and the reward's gradient step, so its line gives the discriminator's cost beside SAC's.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import torch

import mujoco_exp.irl as irl_module
from mujoco_exp import envs
from mujoco_exp.config import OBJECTIVES, IRLConfig
from mujoco_exp.irl import IRLRun
from toytree.errors import UserError


class Timer:
    """Accumulates the wall time of calls to a wrapped function, and env steps made in them."""

    def __init__(self):
        self.seconds, self.steps, self.calls = 0.0, 0, 0

    def wrap(self, fn, phase: dict | None = None):
        def timed(*args, **kw):
            if phase is not None:
                phase["timer"] = self
            start = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                self.seconds += time.perf_counter() - start
                self.calls += 1

        return timed


def demos_path(requested: str, env: str, episodes: int, tmp: Path) -> str:
    if Path(requested).exists():
        return requested
    from mujoco_exp.config import DemosConfig
    from mujoco_exp.demos import record_demos

    actor = Path(f"experts/{env}/train/actor.pt")
    if not actor.exists():
        raise UserError(f"no {requested} and no {actor}: train the {env} expert first")
    print(f"note: {requested} missing; demos from the {env} expert in training ({actor})")
    out = tmp / "demos.npz"
    record_demos(DemosConfig(expert=str(actor), episodes=episodes, eval_episodes=1, out=str(out)))
    return str(out)


def measure(args: argparse.Namespace) -> None:
    torch.set_num_threads(1)
    demos = args.demos or f"experts/{args.env}/demos.npz"
    episodes = 4 if args.env == "Hopper-v5" else 16
    with tempfile.TemporaryDirectory() as tmp:
        config = IRLConfig(
            env=args.env,
            demos=demos_path(demos, args.env, episodes, Path(tmp)),
            expert_episodes=episodes,
            objective=args.objective,
            bootstrap="erb+eqb",
            eval_episodes=args.eval_episodes,
            out=str(Path(tmp) / "run"),
        )
        irl = IRLRun(config)
        timers = {k: Timer() for k in ("update", "batch", "reward", "rollout", "evaluation")}
        phase: dict = {}
        irl.learner.sac.update = timers["update"].wrap(irl.learner.sac.update)
        irl.sac_batch = timers["batch"].wrap(irl.sac_batch)
        irl.update_reward = timers["reward"].wrap(irl.update_reward)
        irl_module.fixed_horizon_states = timers["rollout"].wrap(envs.fixed_horizon_states, phase)
        irl_module.evaluate = timers["evaluation"].wrap(envs.evaluate, phase)
        real_step = irl.learner.eval_env.step

        def counted_step(action):
            phase["timer"].steps += 1
            return real_step(action)

        irl.learner.eval_env.step = counted_step
        for _ in range(args.iterations):
            before = {k: (v.seconds, v.steps, v.calls) for k, v in timers.items()}
            row = irl.iterate()
            dt = {k: v.seconds - before[k][0] for k, v in timers.items()}
            rollout_steps = timers["rollout"].steps - before["rollout"][1]
            eval_steps = timers["evaluation"].steps - before["evaluation"][1]
            updates = timers["update"].calls - before["update"][2]
            per_step = dt["rollout"] / max(rollout_steps, 1)
            full = row["sac_s"] + 10_000 * per_step + dt["reward"]
            print(
                f"iteration {row['iteration']}: {row['iteration_s']:.1f} s in all "
                f"(det return {row['det_return_mean']:.0f})"
            )
            print(
                f"  SAC phase {row['sac_s']:.1f} s: {updates} updates {dt['update']:.1f} s "
                f"({updates / dt['update']:.0f}/s), ERB batches + relabelling "
                f"{dt['batch']:.1f} s, acting + simulation "
                f"{row['sac_s'] - dt['update'] - dt['batch']:.1f} s"
            )
            print(
                f"  learner trajectories {dt['rollout']:.2f} s ({rollout_steps} env steps, "
                f"{per_step * 1e6:.0f} us each), reward step {dt['reward']:.2f} s, "
                f"evaluation {dt['evaluation']:.1f} s ({eval_steps} env steps)"
            )
            print(
                f"  iteration as defined (5000 SAC steps + 10k rollout steps + reward step, "
                f"no evaluation), full-length trajectories: {full:.1f} s (target <= 25 s)"
            )
            print(f"  SAC updates are {dt['update'] / full:.0%} of it")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--demos", help="default: experts/ENV/demos.npz")
    parser.add_argument("--iterations", type=int, default=1)
    parser.add_argument("--eval-episodes", type=int, default=20)
    parser.add_argument("--objective", default="maxentirl", choices=OBJECTIVES)
    args = parser.parse_args()
    try:
        measure(args)
    except UserError as e:  # an unknown env, missing demos, demos of another env
        parser.exit(2, f"{parser.prog}: error: {e}\n")


if __name__ == "__main__":
    main()
