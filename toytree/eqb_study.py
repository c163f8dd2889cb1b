"""The EQB ablations of the MuJoCo stability study, on the tree (``python -m toytree eqb-study``).

Which part of EQB does the work in the toy: the expert's next action a'_E or the soft maximum's
optimism (up to alpha_E log 2 per step)? Each variant is one ToyConfig change from the paper's
ERB + EQB; ERB and MaxEntIRL are the references. The MuJoCo study's ``alpha_E = alpha`` is the
paper's setting here (alpha = alpha_E = 1), and the toy has no automatic temperature, so those
two variants have no toy row. Metrics per (b, eta_pi): the area under the return curve as a
share of the expert's (``claims.auc``) and the first iteration at 90% of the expert's return
(``claims.t90``), mean +- std over seeds.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from toytree.claims import auc, show, show_t90, t90
from toytree.config import ToyConfig
from toytree.runs import expert_return, learning_curves

# (key, label, method, ToyConfig changes): the paper's method first, then its ablations. The
# keys are the run-folder names of the MuJoCo study (results/mujoco/Hopper-v5-eqb-stability).
VARIANTS: tuple[tuple[str, str, str, dict], ...] = (
    ("paper", "ERB + EQB (the paper's soft-max)", "erb+eqb", {}),
    (
        "no-next-action",
        "EQB without a'_E (plumbing: = ERB)",
        "erb+eqb",
        {"eqb_without_next_action": True},
    ),
    ("minus-log2", "EQB soft-max - alpha_E log 2", "erb+eqb", {"eqb_value": "soft-max-minus-log2"}),
    ("hard-max", "EQB hard max", "erb+eqb", {"eqb_value": "hard-max"}),
    (
        "entropy-kept",
        "EQB with the entropy terms (Eq. 22)",
        "erb+eqb",
        {"eqb_value": "entropy-kept"},
    ),
    (
        "policy-entropy-kept",
        "EQB with the policy's entropy term",
        "erb+eqb",
        {"eqb_value": "policy-entropy-kept"},
    ),
    ("frozen-reward", "EQB, reward frozen at init", "erb+eqb", {"reward_lr": 0.0}),
    (
        "sac-plus-bonus",
        "SAC + alpha_E log 2 bonus (no a'_E)",
        "erb+eqb",
        {"eqb_value": "sac-plus-bonus"},
    ),
    ("erb", "ERB", "erb", {}),
    ("maxentirl", "MaxEntIRL", "maxentirl", {}),
)
BRANCHINGS = (10, 15)
POLICY_LRS = (1e-4, 1e-3, 1e-2)


def eqb_study(
    config: ToyConfig, log: Callable[[str], None] = lambda _: None
) -> tuple[str, list[dict]]:
    """Every variant at every (b, eta_pi); returns the text table and its rows."""
    seeds = range(config.seeds)
    rows = []
    for b in BRANCHINGS:
        for lr in POLICY_LRS:
            for key, label, method, change in VARIANTS:
                c = config.with_(branching=b, policy_lr=lr, **change)
                log(f"eqb-study: b={b} eta_pi={lr:g} {label}")
                with np.errstate(all="ignore"):
                    curves = learning_curves(c, method, seeds)
                expert = expert_return(c)
                rows.append(
                    {
                        "branching": b,
                        "policy_lr": lr,
                        "variant": key,
                        "label": label,
                        "auc": auc(curves, expert),
                        "t90": t90(curves, expert),
                        "final": curves[:, -1],
                    }
                )
    width = max(len(label) for _, label, _, _ in VARIANTS)
    lines = [
        f"EQB ablations on the tree: {config.iterations} iterations, {config.seeds} seeds; "
        "AUC = mean return / expert return, T90 = first iteration at 90% of the expert"
    ]
    for b in BRANCHINGS:
        for lr in POLICY_LRS:
            lines += ["", f"b = {b}, eta_pi = {lr:g}", f"  {'variant':<{width}}  {'AUC':<15}  T90"]
            for r in rows:
                if r["branching"] == b and r["policy_lr"] == lr:
                    lines.append(
                        f"  {r['label']:<{width}}  {show(r['auc']):<15}  "
                        f"{show_t90(r['t90'], config.iterations)}"
                    )
    return "\n".join(lines), rows
