#!/usr/bin/env bash
# Runs a queue file of IRL jobs in two lanes, one pinned process per core, at nice 10.
# Each non-comment line of QUEUE is NAME SEED [FLAGS...]; job k goes to lane k mod 2 and
# writes DIR/NAME/seedSEED, where DIR is the queue's folder. The defaults are MaxEntIRL + ERB +
# EQB on Hopper-v5 with the shipped expert; FLAGS come last, so they override any of them
# (--env, --demos, --bootstrap, --objective, --iterations). Every run resumes where it
# stopped, so running the queue again continues it; a run whose metrics.csv already holds all
# its iterations is skipped (committed runs carry no checkpoint, so it would start over).
# Usage: bash results/mujoco/queue.sh QUEUE [ITERATIONS [LANE]]   (ITERATIONS default 20;
# LANE 0 or 1 runs that lane only, on its core, so a lane can start when its core is free)
set -uo pipefail
cd "$(dirname "$0")/../.."
. .venv/bin/activate
queue=$1 iters=${2:-20} only=${3:-} dir=$(dirname "$1")
lane() {  # lane index
  local k=0
  grep -v '^#' "$queue" | while read -r name seed flags; do
    [[ -z $name ]] && continue
    n=$iters
    [[ " $flags " =~ " --iterations "([0-9]+)" " ]] && n=${BASH_REMATCH[1]}
    metrics="$dir/$name/seed$seed/metrics.csv"
    rows=0
    [[ -f $metrics ]] && rows=$(( $(wc -l < "$metrics") - 1 ))
    # A finished run is committed without its checkpoint; rerunning it would start it over.
    if (( k % 2 == $1 && rows < n )); then
      nice -n 10 taskset -c "$1" python -m mujoco_exp irl --env Hopper-v5 \
        --demos experts/Hopper-v5/demos.npz --objective maxentirl --bootstrap erb+eqb \
        --seed "$seed" --iterations "$iters" --eval-episodes 10 $flags \
        --out "$dir/$name/seed$seed" < /dev/null
    fi
    k=$((k + 1))
  done
}
for k in 0 1; do
  [[ -z $only || $only == "$k" ]] && lane "$k" > "$dir/lane$k.log" 2>&1 &
done
wait
