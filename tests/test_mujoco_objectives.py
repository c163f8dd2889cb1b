"""mujoco_exp.objectives: the discriminator's steps run with denormals flushed, and only they."""

import math

import numpy as np
import torch

from mujoco_exp.objectives import Discriminator, flushed_denormals, train_discriminator

TINY = 1e-40  # a float32 denormal: below the smallest normal float32, about 1.2e-38


def tiny_times_one() -> float:
    return torch.tensor([TINY], dtype=torch.float32).mul(1.0).item()


def test_flushed_denormals_zeroes_denormals_inside_the_block_only():
    assert tiny_times_one() != 0.0
    with flushed_denormals():
        assert tiny_times_one() == 0.0
    assert tiny_times_one() != 0.0


def test_train_discriminator_separates_the_classes_and_restores_the_setting():
    torch.manual_seed(0)
    disc = Discriminator(obs_dim=3, width=16, blocks=1)
    optimizer = torch.optim.Adam(disc.parameters(), lr=1e-2)
    expert, learner = torch.ones(50, 3), -torch.ones(50, 3)
    loss = train_discriminator(disc, optimizer, expert, learner, 50, 20, np.random.default_rng(0))
    assert loss < math.log(2)  # below chance: the mean over the steps, the first ones included
    assert bool(disc(expert).min() > 0) and bool(disc(learner).max() < 0)
    assert tiny_times_one() != 0.0
