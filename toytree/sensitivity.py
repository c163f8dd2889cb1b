"""Which claims hold under which settings: the open choices, n, the batch and the budget.

Each row reruns the experiments a change can affect, with one ToyConfig field changed (for the
shaky-hands-only fields, in that experiment only; the 500-iteration budget cuts the reference
curves instead of rerunning), and checks claims (a)-(d) again.
"""

from __future__ import annotations

from collections.abc import Callable

from toytree.claims import ClaimChecker
from toytree.config import ToyConfig
from toytree.experiments import Curves, merge, only, run_experiments

# (row label, scope, ToyConfig changes); scope: "all", "shaky" (that experiment only), "cut"
VARIANTS: tuple[tuple[str, str, dict], ...] = (
    ("as chosen (ToyConfig defaults)", "all", {}),
    ("reward weighting: indicator (sets of pairs)", "all", {"reward_weighting": "indicator"}),
    ("reward weighting: count (every visit)", "all", {"reward_weighting": "count"}),
    ("no policy step at the expert states of a batch", "all", {"policy_on_expert_states": False}),
    ("step normalisation: distinct", "all", {"step_normalisation": "distinct"}),
    ("step normalisation: mean", "all", {"step_normalisation": "mean"}),
    ("EQB keeps the appendix's entropy terms", "all", {"eqb_value": "entropy-kept"}),
    ("n = 1 SAC update per reward update", "all", {"sac_updates": 1}),
    ("n = 30 SAC updates per reward update", "all", {"sac_updates": 30}),
    ("batch size 32", "all", {"batch_size": 32}),
    ("batch size 300", "all", {"batch_size": 300}),
    ("half the iteration budget (the reference curves, cut)", "cut", {}),
    ("twice the iteration budget", "all", {"iterations": "x2"}),
    (
        "shaky hands: a leaf ends the episode (no absorbing leaf)",
        "shaky",
        {"absorbing_leaf": False},
    ),
    ("shaky hands: return = final path level", "shaky", {"parent_return": "final"}),
    ("shaky hands: gamma = 1 (as the plain toy)", "shaky", {"gamma": 1.0}),
    ("shaky hands: gamma = 0.99", "shaky", {"gamma": 0.99}),
    ("shaky hands: gamma = 0.9", "shaky", {"gamma": 0.9}),
)


def cut(curves: Curves, iterations: int) -> Curves:
    return Curves(**{**curves.__dict__, "returns": curves.returns[:, : iterations + 1]})


def sensitivity_table(
    config: ToyConfig,
    seeds: range,
    workers: int,
    log: Callable[[str], None],
    variants: tuple[tuple[str, str, dict], ...] = VARIANTS,
) -> str:
    """Run each variant and return the table (one row per variant, PASS/FAIL per claim)."""
    rows = []
    reference = None
    for name, scope, change in variants:
        log(f"sensitivity: {name}")
        change = {k: 2 * getattr(config, k) if v == "x2" else v for k, v in change.items()}
        if scope == "cut":
            curves = cut(reference, config.iterations // 2)
        elif scope == "shaky":
            shaky = run_experiments(
                config, seeds, workers, False, experiments=("shaky",), shaky_changes=change
            )
            curves = merge(only(reference, "tree"), shaky)
        else:
            curves = run_experiments(config.with_(**change), seeds, workers, progress=False)
        if reference is None:
            reference = curves
        claims = ClaimChecker(curves).all()
        rows.append((name, ["PASS" if c.passed else "FAIL" for c in claims]))
    width = max(len(name) for name, _ in rows)
    lines = [f"{'setting':<{width}}   (a)   (b)   (c)   (d)"]
    for name, verdicts in rows:
        lines.append(f"{name:<{width}}   " + "  ".join(f"{v:<4}" for v in verdicts))
    return "\n".join(lines)
