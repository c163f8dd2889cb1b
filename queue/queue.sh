#!/usr/bin/env bash
# Runs a queue file of IRL jobs on two lanes, one pinned process per core, at nice 10.
# Each non-comment line of QUEUE is NAME SEED [FLAGS...] and writes DIR/NAME/seedSEED, where DIR
# is the queue's folder. The defaults are MaxEntIRL + ERB + EQB on Hopper-v5 with the shipped
# expert; FLAGS come last, so they override any of them (--env, --demos, --bootstrap,
# --objective, --iterations).
# Each lane walks the queue in order and takes the first run that is neither finished nor held
# by the other lane (an flock on DIR/.locks/NAME-seedSEED, released when its process ends, so a
# killed session leaves no stale lock). Lanes thus stay busy whatever the runs cost, and the
# queue's first lines finish first. Every run resumes where it stopped, so running the queue
# again continues it; a run whose metrics.csv already holds all its iterations is skipped
# (finished runs are committed without their checkpoint, so it would start over).
# A queue whose file holds the line "#! transfer" runs `mujoco_exp transfer` instead (Hopper-v5,
# 10 evaluation episodes, FLAGS last); such a run is finished at --steps / 10000 rows (200000 by
# default), and a line whose --reward snapshot does not exist yet is passed over until it does
# (an IRL run of another queue writes it).
# Usage: bash queue/queue.sh QUEUE [ITERATIONS [LANE]]   (ITERATIONS default 20;
# LANE 0 or 1 runs that lane only, on its core, so a lane can start when its core is free)
set -uo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
queue=$1 iters=${2:-20} only=${3:-} dir=$(dirname "$1")
mkdir -p "$dir/.locks"
transfer=0
grep -qx '#! transfer' "$queue" && transfer=1
lane() {  # lane index = core
  grep -v '^#' "$queue" | while read -r name seed flags; do
    [[ -z $name ]] && continue
    n=$iters
    [[ " $flags " =~ " --iterations "([0-9]+)" " ]] && n=${BASH_REMATCH[1]}
    if ((transfer)); then
      n=20
      [[ " $flags " =~ " --steps "([0-9]+)" " ]] && n=$((BASH_REMATCH[1] / 10000))
      if [[ " $flags " =~ " --reward "([^ ]+)" " && ! -f ${BASH_REMATCH[1]} ]]; then
        continue  # its snapshot is still to be written
      fi
    fi
    metrics="$dir/$name/seed$seed/metrics.csv"
    rows=0
    [[ -f $metrics ]] && rows=$(($(wc -l < "$metrics") - 1))
    ((rows >= n)) && continue
    # -n: a run the other lane holds is skipped, not waited for; -E 75 tells that case apart.
    if ((transfer)); then
      command=(transfer --env Hopper-v5 --seed "$seed" --eval-episodes 10)
    else
      command=(irl --env Hopper-v5 --demos experts/Hopper-v5/demos.npz --objective maxentirl
        --bootstrap erb+eqb --seed "$seed" --iterations "$iters" --eval-episodes 10)
    fi
    flock -n -E 75 "$dir/.locks/$name-seed$seed" \
      nice -n 10 taskset -c "$1" python -m mujoco_exp "${command[@]}" $flags \
      --out "$dir/$name/seed$seed" < /dev/null
    rc=$?
    ((rc == 75)) && echo "lane $1: $name seed $seed is held by the other lane"
    ((rc != 0 && rc != 75)) && echo "lane $1: $name seed $seed exited with $rc"
  done
}
for k in 0 1; do
  [[ -z $only || $only == "$k" ]] && lane "$k" >> "$dir/lane$k.log" 2>&1 &
  sleep 2  # lane 0 takes the first run before lane 1 looks
done
wait
