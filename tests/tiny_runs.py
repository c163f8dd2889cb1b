"""Settings shared by the tests that run the mujoco_exp command line: the smallest IRL run."""

ENV = "InvertedPendulum-v5"  # action space [-3, 3], 4 observations
TINY = (
    "--expert-episodes 1 --iterations 1 --sac-steps 40 --random-steps 20 --batch-size 16 "
    "--hidden 16 --learner-episodes 1 --horizon 10 --eval-episodes 1"
).split()
