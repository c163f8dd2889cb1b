#!/usr/bin/env bash
# Expert training chain (issue 4), one core: InvertedDoublePendulum-v5, Walker2d-v5, then the
# continuation of Hopper-v5's run (its shipped expert is the 210k-step best actor).
# Launch:  nohup taskset -c 1 nice -n 5 bash experts/train_chain.sh >> experts/train_chain.log 2>&1 &
# Re-running it resumes each run from its last checkpoint (a finished run returns at once).
# These three runs started before train-expert's default became f-IRL's 10k random steps, so
# they name the 1000 they were started with (a resume must match its run's config).
set -euo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
python -m mujoco_exp train-expert --env InvertedDoublePendulum-v5 --seed 0 --steps 60000 --random-steps 1000 \
  --eval-every 5000 --checkpoint-every 10000 --out experts/InvertedDoublePendulum-v5/train
# Walker2d and Hopper checkpoints keep the newest 100k replay transitions (about 9-11 MB), so a
# checkpoint is small enough to commit; a resume continues with that part of the buffer
# (documented choice).
python -m mujoco_exp train-expert --env Walker2d-v5 --seed 0 --steps 1000000 --random-steps 1000 \
  --eval-every 10000 --checkpoint-every 50000 --checkpoint-buffer 100000 \
  --out experts/Walker2d-v5/train
python -m mujoco_exp train-expert --env Hopper-v5 --seed 0 --steps 1000000 --random-steps 1000 \
  --eval-every 10000 --checkpoint-every 50000 --checkpoint-buffer 100000 \
  --out experts/Hopper-v5/train
