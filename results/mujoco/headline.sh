#!/usr/bin/env bash
# The Hopper headline runs of issue 4, as `sweep` calls over run folders in results/mujoco/
# (results/mujoco/Hopper-v5/maxentirl_BOOTSTRAP/seedN). Every run is resumable: re-running this
# script with a larger ITERATIONS continues each run from its last finished iteration.
# Seeds go one at a time so that every method gets the same number of seeds at any moment.
# Usage (from the repository root): bash results/mujoco/headline.sh ITERATIONS [SEEDS...]
set -euo pipefail
cd "$(dirname "$0")/../.."
. .venv/bin/activate
iters=${1:-60}; shift || true
seeds=("$@"); [ ${#seeds[@]} -gt 0 ] || seeds=(0 1 2)
for seed in "${seeds[@]}"; do
  python -m mujoco_exp sweep --envs Hopper-v5 --seeds "$seed" --jobs 2 \
    --methods maxentirl:erb+eqb,maxentirl:none,maxentirl:erb \
    --demos experts/Hopper-v5/demos.npz --iterations "$iters" --eval-episodes 10 \
    --out results/mujoco
done
