"""The committed toy EQB study (results/toytree/eqb_study.csv) is what the code computes."""

import csv
from pathlib import Path

import numpy as np
import pytest

from toytree import ToyConfig, expert_return, learning_curves
from toytree.claims import auc
from toytree.eqb_study import VARIANTS

ROOT = Path(__file__).resolve().parents[2]


def committed() -> dict[tuple[int, float, str], list[float]]:
    found: dict[tuple[int, float, str], list[float]] = {}
    with open(ROOT / "results" / "toytree" / "eqb_study.csv", newline="") as f:
        for row in csv.DictReader(f):
            key = (int(row["branching"]), float(row["policy_lr"]), row["variant"])
            found.setdefault(key, []).append(float(row["auc"]))
    return found


def test_every_variant_at_every_grid_point_with_five_seeds():
    found = committed()
    assert len(found) == 2 * 3 * len(VARIANTS)
    assert all(len(v) == 5 for v in found.values())


@pytest.mark.parametrize("key", ["paper", "sac-plus-bonus"])
def test_committed_row_recomputes_to_its_last_digits(key):
    """One grid point (b = 10, eta_pi = 1e-2, where 1000 iterations run fastest).

    Not bit for bit: another CPU may round differently in the last bit (measured: 1 ulp in one
    seed's AUC of `sac-plus-bonus` on an AMD EPYC with AVX2 and no AVX-512, against the machine
    that wrote the file). Bit-identical reruns on one machine are tested in
    test_learner.py."""
    _, _, method, change = next(v for v in VARIANTS if v[0] == key)
    config = ToyConfig(branching=10, policy_lr=1e-2, **change)
    with np.errstate(all="ignore"):
        curves = learning_curves(config, method, range(5))
    recomputed = auc(curves, expert_return(config))
    np.testing.assert_allclose(recomputed, committed()[(10, 1e-2, key)], rtol=1e-12, atol=0)


def test_plumbing_variant_equals_erb_in_the_committed_study():
    found = committed()
    for b in (10, 15):
        for lr in (1e-4, 1e-3, 1e-2):
            assert found[(b, lr, "no-next-action")] == found[(b, lr, "erb")]


def test_the_policy_s_entropy_term_alone_lies_between_the_paper_and_both_terms():
    """README: keeping only the policy's entropy term lies between the paper's EQB and the
    appendix's form with both terms, in area, at every grid point."""
    area = {k: np.mean(v) for k, v in committed().items()}
    for b in (10, 15):
        for lr in (1e-4, 1e-3, 1e-2):
            paper, both = area[(b, lr, "paper")], area[(b, lr, "entropy-kept")]
            assert paper < area[(b, lr, "policy-entropy-kept")] < both, (b, lr)
