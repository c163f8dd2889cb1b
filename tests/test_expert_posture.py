"""experts/halfcheetah_posture.py: the check behind the experts README's "on its back"."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "experts" / "halfcheetah_posture.py"
spec = importlib.util.spec_from_file_location("halfcheetah_posture", SCRIPT)
halfcheetah_posture = importlib.util.module_from_spec(spec)
spec.loader.exec_module(halfcheetah_posture)


def test_fraction_on_back_counts_pitches_past_vertical():
    # 3.2 and -2.0 are past pi / 2 either way; 0, 1.0 and exactly pi / 2 are not.
    pitches = np.array([0.0, 3.2, -2.0, 1.0, np.pi / 2])
    assert halfcheetah_posture.fraction_on_back(pitches) == pytest.approx(2 / 5)


def test_the_abandoned_seed_0_expert_runs_on_its_back():
    """The experts README says seed 0's best actor spends 99% of its steps upside down."""
    path = ROOT / "experts" / "HalfCheetah-v5" / "seed0-flipped" / "actor_best.pt"
    [(ret, on_back, speed)] = halfcheetah_posture.posture(str(path), episodes=1)
    assert on_back > 0.95
    assert 2000 < ret < 2400
    assert speed > 2.0


def test_an_actor_of_another_env_is_one_line_exit_2():
    actor = ROOT / "experts" / "Hopper-v5" / "expert_actor.pt"
    done = subprocess.run([sys.executable, str(SCRIPT), str(actor)], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"halfcheetah_posture: error: {actor} is an actor for Hopper-v5, not HalfCheetah-v5"
    ]
