"""mujoco_exp.objectives: f-IRL's discriminator, layer by layer, and its steps, which run with
denormals flushed, and only they."""

import math

import numpy as np
import torch

from mujoco_exp.config import IRLConfig
from mujoco_exp.objectives import (
    Discriminator,
    ReluDiscriminator,
    flushed_denormals,
    make_discriminator,
    train_discriminator,
)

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


def test_the_default_discriminator_is_firls_layer_for_layer():
    """f-IRL's ResNetAIRLDisc with its MuJoCo configs' disc block: Linear(obs, 128) without an
    activation, 2 residual blocks x + tanh(Linear(128, 128)), Linear(128, 1), the logit clamped
    to [-10, 10], and nothing else (no ReLU, no batch norm)."""
    config = IRLConfig()
    assert (config.disc_net, config.disc_blocks) == ("firl", 2)
    disc = make_discriminator(config.disc_net, 11, config.disc_blocks)
    assert isinstance(disc, Discriminator)
    kinds = [type(m).__name__ for m in disc.modules() if not list(m.children())]
    assert kinds == ["Linear", "Linear", "Tanh", "Linear", "Tanh", "Linear"]
    shapes = [tuple(m.weight.shape) for m in disc.modules() if isinstance(m, torch.nn.Linear)]
    assert shapes == [(128, 11), (128, 128), (128, 128), (1, 128)]
    obs = torch.randn(7, 11)
    x = obs @ disc.inp.weight.T + disc.inp.bias  # no activation after the first layer
    for block in disc.blocks:
        x = x + torch.tanh(x @ block[0].weight.T + block[0].bias)
    expected = (x @ disc.out.weight.T + disc.out.bias).squeeze(-1)
    torch.testing.assert_close(disc(obs), expected, rtol=0, atol=1e-6)
    assert len(make_discriminator("firl", 27, 5).blocks) == 5  # f-IRL's Ant: 6 layer blocks


def test_the_discriminator_logit_is_clamped_to_plus_minus_ten():
    disc = Discriminator(obs_dim=3)
    obs = torch.randn(5, 3)
    with torch.no_grad():
        disc.out.bias.fill_(1e3)
        assert torch.equal(disc(obs), torch.full((5,), 10.0))
        disc.out.bias.fill_(-1e3)
        assert torch.equal(disc(obs), torch.full((5,), -10.0))
        disc.out.bias.fill_(0.0)
        assert disc(obs).abs().max() < 10  # inside the clamp, the logit itself


def test_the_relu_discriminator_is_kept_as_the_old_runs_had_it():
    """``--disc-net relu``: three residual blocks of ReLU, Linear, ReLU, Linear; no clamp."""
    disc = make_discriminator("relu", 11, blocks=2)  # blocks are the firl net's only
    assert isinstance(disc, ReluDiscriminator) and len(disc.blocks) == 3
    kinds = [type(m).__name__ for m in disc.blocks[0]]
    assert kinds == ["ReLU", "Linear", "ReLU", "Linear"]
    with torch.no_grad():
        disc.out[1].bias.fill_(1e3)
    assert disc(torch.randn(4, 11)).min() > 10
