#!/usr/bin/env bash
# Hopper-v5 run folders (the layout of `sweep --out results/mujoco`) in two lanes, one per core.
# Each lane is a list of jobs BOOTSTRAP[@FRACTION]:SEED[:ITERATIONS]; every run resumes where it
# stopped. A job with @FRACTION is an ERB expert-fraction ablation run and goes to
# results/mujoco/Hopper-v5-erb-fraction/.
# Usage: bash queue/lanes.sh ITERATIONS "LANE0 JOBS" "LANE1 JOBS"
#   e.g. bash queue/lanes.sh 60 "none:0 erb:0 erb@0.25:0:40" "none:1 erb@0.75:0:40"
set -uo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
iters=$1
lane() {  # core jobs...
  local core=$1; shift
  for job in $*; do
    IFS=: read -r method seed n <<< "$job"
    bootstrap=${method%%@*}
    root=results/mujoco/Hopper-v5 fraction=0.5
    if [[ $method == *@* ]]; then
      fraction=${method##*@} root=results/mujoco/Hopper-v5-erb-fraction
    fi
    taskset -c "$core" python -m mujoco_exp irl --env Hopper-v5 \
      --demos experts/Hopper-v5/demos.npz --objective maxentirl --bootstrap "$bootstrap" \
      --expert-fraction "$fraction" --seed "$seed" --iterations "${n:-$iters}" \
      --eval-episodes 10 --out "$root/maxentirl_$method/seed$seed"
  done
}
lane 0 "$2" > results/mujoco/lane0.log 2>&1 &
lane 1 "$3" > results/mujoco/lane1.log 2>&1 &
wait
