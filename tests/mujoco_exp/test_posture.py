"""mujoco_exp.posture: the check behind the experts README's "on its back"."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mujoco_exp.posture import actor_posture, fraction_on_back, posture
from toytree.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
HALFCHEETAH = ROOT / "experts" / "HalfCheetah-v5"


def test_fraction_on_back_counts_pitches_past_vertical():
    # 3.2 and -2.0 are past pi / 2 either way; 0, 1.0 and exactly pi / 2 are not.
    pitches = np.array([0.0, 3.2, -2.0, 1.0, np.pi / 2])
    assert fraction_on_back(pitches) == pytest.approx(2 / 5)


def test_a_still_cheetah_stays_upright_for_the_whole_episode():
    """Zero torques: HalfCheetah never terminates, so 1000 steps, none on its back, and a
    return of about 0 (no control cost, a little drift)."""
    [row] = posture("HalfCheetah-v5", lambda obs: np.zeros(6), episodes=1)
    assert row.on_back == 0.0
    assert abs(row.episode_return) < 50


@pytest.mark.parametrize("folder", ["seed0-flipped", "seed1-flipped"])
def test_the_dropped_halfcheetah_experts_run_on_their_backs(folder):
    """The experts README says the seed 0 and seed 1 runs (1000 random steps) ran on their
    backs, 99% of the steps."""
    actor = next((HALFCHEETAH / folder).glob("actor*.pt"))
    [row] = actor_posture(str(actor), episodes=1)
    assert row.on_back > 0.95
    assert 1500 < row.episode_return < 2400


def test_posture_is_refused_for_an_env_without_a_pitch_angle():
    with pytest.raises(UserError, match="posture is defined for HalfCheetah-v5"):
        posture("Ant-v5", lambda obs: np.zeros(8), episodes=1)


def test_the_posture_command_prints_one_line_per_episode_and_refuses_bad_input(tmp_path):
    actor = ROOT / "experts" / "Hopper-v5" / "expert_actor.pt"

    def run(*args):
        cmd = [sys.executable, "-m", "mujoco_exp", "posture", *map(str, args)]
        return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)

    done = run(actor, "--episodes", 2)
    assert done.returncode == 0
    lines = done.stdout.splitlines()
    assert [line.split(":")[0] for line in lines] == ["episode 0", "episode 1"]
    assert all("on its back 0% of steps" in line for line in lines)
    for args, message in [
        ((actor, "--episodes", 0), "--episodes must be positive, got 0"),
        ((tmp_path / "none.pt",), f"expert actor {tmp_path / 'none.pt'} not found"),
    ]:
        failed = run(*args)
        assert failed.returncode == 2
        assert failed.stderr.strip().splitlines() == [f"mujoco_exp: error: {message}"]
