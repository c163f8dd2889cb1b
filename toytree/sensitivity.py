"""Which claims hold under which settings: the open choices, n, the batch and the budget.

Each row reruns every experiment with one field of ToyConfig changed (the iteration budget of
500 truncates the reference run's curves instead) and checks claims (a)-(d) again.
"""

from __future__ import annotations

from collections.abc import Callable

from toytree.claims import ClaimChecker
from toytree.config import ToyConfig
from toytree.experiments import Curves, run_experiments

VARIANTS: tuple[tuple[str, dict], ...] = (
    ("as chosen (ToyConfig defaults)", {}),
    ("reward weighting: indicator (sets of pairs)", {"reward_weighting": "indicator"}),
    ("reward weighting: count (every visit)", {"reward_weighting": "count"}),
    ("no policy step at the expert states of a batch", {"policy_on_expert_states": False}),
    ("step normalisation: distinct", {"step_normalisation": "distinct"}),
    ("step normalisation: mean", {"step_normalisation": "mean"}),
    ("EQB keeps the appendix's entropy terms", {"eqb_entropy": "kept"}),
    ("parent-action return: final path level", {"parent_return": "final"}),
    ("n = 1 SAC update per reward update", {"sac_updates": 1}),
    ("n = 30 SAC updates per reward update", {"sac_updates": 30}),
    ("batch size 32", {"batch_size": 32}),
    ("batch size 300", {"batch_size": 300}),
    ("budget 500 iterations (the reference curves, cut)", {"truncate": 500}),
    ("budget 2000 iterations", {"iterations": 2000}),
)


def truncated(curves: Curves, iterations: int) -> Curves:
    cut = Curves(**{**curves.__dict__})
    cut.returns = curves.returns[:, : iterations + 1]
    return cut


def sensitivity_table(
    config: ToyConfig,
    seeds: range,
    workers: int,
    log: Callable[[str], None],
    variants: tuple[tuple[str, dict], ...] = VARIANTS,
) -> str:
    """Run each variant and return the table (one row per variant, PASS/FAIL per claim)."""
    rows = []
    reference = None
    for name, change in variants:
        log(f"sensitivity: {name}")
        if "truncate" in change:
            budget = min(change["truncate"], config.iterations)
            curves = truncated(reference, budget) if reference is not None else None
        else:
            curves = run_experiments(config.with_(**change), seeds, workers, progress=False)
            if not change:
                reference = curves
        if curves is None:
            continue
        claims = ClaimChecker(curves).all()
        rows.append((name, ["PASS" if c.passed else "FAIL" for c in claims]))
    width = max(len(name) for name, _ in rows)
    lines = [f"{'setting':<{width}}   (a)   (b)   (c)   (d)"]
    lines += [
        f"{name:<{width}}   " + "  ".join(f"{v:<4}" for v in verdicts) for name, verdicts in rows
    ]
    return "\n".join(lines)
