"""RL from demonstrations on Stable-Baselines3: SB3's SAC vs ``ERBSAC`` (ERB + EQB), true reward.

Both learn InvertedDoublePendulum-v5 (by default) on its true reward with SB3's default SAC
settings; ``erb+eqb`` also puts the shipped expert demos in every batch (ERB, expert fraction
0.5) and gives their rows EQB's target. Every ``--eval-every`` environment steps the policy is
evaluated (deterministic, ``--eval-episodes`` seeded episodes); the score is the first step at
which the mean reaches ``--level`` (0.9) times the expert's return: the demonstrations' average
return (``demo_return_mean`` in the demos' .json), as in the paper (its Table 2). A run stops
there unless ``--full-curves``.

    python benchmarks/sb3_rl_from_demos.py --seeds 3 --steps 100000 \
        --out results/mujoco/InvertedDoublePendulum-v5-sb3-rlfd

Writes under ``--out``: ``METHOD/seedSEED/curve.csv`` (the layout of every study folder), one
per finished run (a rerun skips those, so an interrupted benchmark resumes run by run;
``settings.json`` refuses other settings),
``curves.csv``, ``steps_to_level.csv`` and ``sb3_rl_from_demos.png``; prints the table.
Cost: about 40-48 environment steps/s (one SAC update each, batch 256) on one core of the
project's 2-core machine with the other core busy.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np
import torch

from mujoco_exp.demos import read_demos
from mujoco_exp.envs import make_env
from mujoco_exp.results import expert_return

METHODS = ("sac", "erb", "erb+eqb")
COLUMNS = ("method", "seed", "step", "det_return_mean", "det_return_std", "wall_s")


def evaluate(model, env, episodes: int, seed: int) -> tuple[float, float]:
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=10_000 * seed + k)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, terminated, truncated, _ = env.step(action)
            total, done = total + float(r), terminated or truncated
        returns.append(total)
    return float(np.mean(returns)), float(np.std(returns))


def run_one(args: argparse.Namespace, method: str, seed: int, level: float) -> list[dict]:
    """One learning run; its evaluation rows."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    from mujoco_exp.sb3 import ERBSAC

    settings = dict(seed=seed, device="cpu", verbose=0)
    env = make_env(args.env)
    if method == "sac":
        model = SAC("MlpPolicy", env, **settings)
    else:
        model = ERBSAC(
            "MlpPolicy",
            env,
            expert=read_demos(args.demos),
            expert_fraction=args.expert_fraction,
            eqb=method == "erb+eqb",
            alpha_expert=args.alpha_expert,
            **settings,
        )
    eval_env = make_env(args.env)
    rows: list[dict] = []
    start = time.time()

    def record() -> float:
        mean, std = evaluate(model, eval_env, args.eval_episodes, seed)
        wall = round(time.time() - start, 1)
        values = (method, seed, model.num_timesteps, mean, std, wall)
        rows.append(dict(zip(COLUMNS, values, strict=True)))
        print(f"  {method} s{seed} step {model.num_timesteps}: {mean:.1f}", flush=True)
        return mean

    class Evaluate(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % args.eval_every:
                return True
            return args.full_curves or record() < level  # False stops learn()

    model.learn(args.steps, callback=Evaluate())
    if not rows or rows[-1]["step"] != model.num_timesteps:
        record()  # the budget's last step, when it is no evaluation step
    return rows


def steps_to_level(rows: list[dict], level: float) -> int | None:
    return next((int(r["step"]) for r in rows if float(r["det_return_mean"]) >= level), None)


def plot(curves: list[dict], level: float, expert: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for i, method in enumerate(sorted({r["method"] for r in curves})):
        seeds = sorted({r["seed"] for r in curves if r["method"] == method})
        for seed in seeds:
            rows = [r for r in curves if r["method"] == method and r["seed"] == seed]
            x = [int(r["step"]) for r in rows]
            y = [float(r["det_return_mean"]) for r in rows]
            label = method if seed == seeds[0] else None  # one legend entry per method
            ax.plot(x, y, color=f"C{i}", alpha=0.7, marker=".", label=label)
    ax.axhline(level, color="k", ls="--", lw=1, label=f"{level / expert:.0%} of the expert")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("deterministic return")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--env", default="InvertedDoublePendulum-v5")
    parser.add_argument("--demos", default="experts/{env}/demos.npz")
    parser.add_argument("--methods", default="sac,erb+eqb", help=f"comma-separated, of {METHODS}")
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1")
    parser.add_argument(
        "--only-seeds",
        default="",
        help="comma-separated seeds among 0..N-1 to run and tabulate (two processes can then "
        "run different seeds of one method into the same --out)",
    )
    parser.add_argument("--steps", type=int, default=100_000, help="environment steps per run")
    parser.add_argument("--eval-every", type=int, default=5000)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--expert-fraction", type=float, default=0.5)
    parser.add_argument("--alpha-expert", type=float, default=1.0)
    parser.add_argument("--level", type=float, default=0.9, help="share of the expert's return")
    parser.add_argument("--full-curves", action="store_true", help="run on after the level")
    parser.add_argument("--out", default="runs/sb3_rl_from_demos")
    args = parser.parse_args()
    args.demos = args.demos.format(env=args.env)
    methods = args.methods.split(",")
    seeds = list(range(args.seeds))
    if args.only_seeds:
        try:
            seeds = [int(k) for k in args.only_seeds.split(",")]
        except ValueError:
            parser.error(f"--only-seeds: comma-separated integers, got {args.only_seeds!r}")
        if not set(seeds) <= set(range(args.seeds)):
            parser.error(f"--only-seeds must be among 0..{args.seeds - 1}")
    if set(methods) - set(METHODS):
        parser.error(f"--methods: choose from {METHODS}")
    expert = expert_return(args.demos)
    if expert is None:
        parser.error(f"no demo_return_mean in {Path(args.demos).with_suffix('.json')}")
    level = args.level * expert
    torch.set_num_threads(1)  # one core per benchmark process, as every run in this project

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # Finished runs are reused, so they must come from the same settings (more seeds or
    # methods may be added).
    settings = {
        k: v for k, v in vars(args).items() if k not in ("seeds", "only_seeds", "methods", "out")
    }
    saved = out / "settings.json"
    if saved.exists() and json.loads(saved.read_text()) != settings:
        parser.error(f"{out} holds runs of other settings ({saved}); use another --out")
    saved.write_text(json.dumps(settings, indent=2))
    curves: list[dict] = []
    for seed in seeds:
        for method in methods:
            path = out / method / f"seed{seed}" / "curve.csv"
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                rows = run_one(args, method, seed, level)
                tmp = path.with_suffix(".tmp")
                with tmp.open("w", newline="") as f:
                    writer = csv.DictWriter(f, COLUMNS)
                    writer.writeheader()
                    writer.writerows(rows)
                tmp.replace(path)  # a run counts as done only once its file is whole
            with path.open() as f:
                curves += list(csv.DictReader(f))

    with (out / "curves.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(curves)
    print(
        f"\n{args.env}: steps to {args.level:.0%} of the expert's return {expert:.1f} "
        f"(= {level:.1f}); '-' = not within {args.steps} steps"
    )
    with (out / "steps_to_level.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["method", "seed", "steps_to_level", "last_step", "wall_s", "steps_per_s"])
        for method in methods:
            hits = []
            for seed in seeds:
                rows = [r for r in curves if r["method"] == method and int(r["seed"]) == seed]
                hit = steps_to_level(rows, level)
                last, wall = int(rows[-1]["step"]), float(rows[-1]["wall_s"])
                writer.writerow(
                    [
                        method,
                        seed,
                        hit if hit is not None else "",
                        last,
                        wall,
                        round(last / wall, 1),
                    ]
                )
                hits.append(hit)
                print(
                    f"  {method:8} seed {seed}: {hit if hit is not None else '-':>8}  "
                    f"({last} steps in {wall:.0f} s, {last / wall:.1f} steps/s)"
                )
            reached = [h for h in hits if h is not None]
            median = f"{np.median(reached):.0f}" if len(reached) == len(hits) else "-"
            print(f"  {method:8} median: {median} ({len(reached)}/{len(hits)} reached)")
    plot(curves, level, expert, out / "sb3_rl_from_demos.png")
    print(f"figure and tables in {out}")


if __name__ == "__main__":
    main()
