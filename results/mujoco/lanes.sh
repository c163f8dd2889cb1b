#!/usr/bin/env bash
# Run folders of the Hopper headline (the layout of `sweep --out results/mujoco`) in two lanes,
# one per core, each lane a list of BOOTSTRAP:SEED runs; every run resumes where it stopped.
# Usage: bash results/mujoco/lanes.sh ITERATIONS "LANE0 RUNS" "LANE1 RUNS"
#   e.g. bash results/mujoco/lanes.sh 20 "erb+eqb:0 erb:0 erb:1" "none:0 erb+eqb:1 none:1"
set -uo pipefail
cd "$(dirname "$0")/../.."
. .venv/bin/activate
iters=$1
lane() {  # core runs...
  local core=$1; shift
  for job in $*; do
    b=${job%%:*}; s=${job##*:}
    taskset -c "$core" python -m mujoco_exp irl --env Hopper-v5 \
      --demos experts/Hopper-v5/demos.npz --objective maxentirl --bootstrap "$b" --seed "$s" \
      --iterations "$iters" --eval-episodes 10 --out "results/mujoco/Hopper-v5/maxentirl_$b/seed$s"
  done
}
lane 0 "$2" > results/mujoco/lane0.log 2>&1 &
lane 1 "$3" > results/mujoco/lane1.log 2>&1 &
wait
