"""Correctness anchor: SAC alone (f-IRL defaults) on InvertedPendulum-v5 reaches return 1000.

Trains ``train-expert`` in a temporary folder and prints its curve and the first evaluation
at which the deterministic return is the maximum, 1000.

    python benchmarks/mujoco_sac_anchor.py [--steps 15000] [--seed 0]
"""

from __future__ import annotations

import argparse
import tempfile

from mujoco_exp.config import ExpertConfig
from mujoco_exp.expert import train_expert


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=15_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run = train_expert(
            ExpertConfig(
                env="InvertedPendulum-v5",
                seed=args.seed,
                steps=args.steps,
                eval_every=1000,
                eval_episodes=5,
                random_steps=1000,  # f-IRL's learner setting; 10k would be most of the run
                checkpoint_every=args.steps,
                out=tmp,
            )
        )
        rows = run.rows()
    print("step  deterministic  stochastic  wall_s")
    for r in rows:
        print(
            f"{r['step']:>6} {float(r['det_return_mean']):10.1f} "
            f"{float(r['stoch_return_mean']):10.1f} {r['wall_s']:>8}"
        )
    hit = next((r["step"] for r in rows if float(r["det_return_mean"]) >= 1000), None)
    print(
        f"first evaluation at 1000: step {hit}"
        if hit
        else f"FAIL: never reached 1000 in {args.steps} steps"
    )


if __name__ == "__main__":
    main()
