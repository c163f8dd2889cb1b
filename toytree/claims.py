"""The paper's toy claims (a)-(d), checked on learning curves, with PASS or FAIL.

Two metrics, both per seed, reported as mean +- std over seeds:

- T90: the first iteration at which the return reaches 90% of the expert's return (the
  paper's Table 4 metric); a seed that never gets there within the budget counts as
  budget + 1 and is shown as ">budget".
- AUC: the mean return over iterations 0..I divided by the expert's return, the normalised
  area under the learning curve. It is defined for every curve, also where T90 is censored,
  and measures an advantage over the whole run, which is what the figures show.

Claim (a) is about reaching the expert's return, so it uses T90; (b) and (c) compare the size
of advantages across the grid, so they use AUC (the T90 view is printed beside it); (d) uses
the plateau, the mean return over the last 10% of iterations. "A beats B" always requires
every seed of A to beat every seed of B (no overlap of the seeds' ranges).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toytree import stats
from toytree.errors import UserError
from toytree.experiments import Curves
from toytree.levels import counted, first_at_or_above

MUCH_FASTER = 1.5  # "much faster": at least 1.5 times fewer iterations to 90%
PLATEAU_FRACTION = 0.1


@dataclass(frozen=True)
class Claim:
    key: str
    statement: str
    rule: str
    lines: tuple[str, ...]
    passed: bool

    def report(self) -> str:
        verdict = "PASS" if self.passed else "FAIL"
        body = "\n".join(f"    {line}" for line in self.lines)
        return f"({self.key}) {self.statement}\n    rule: {self.rule}\n{body}\n    -> {verdict}"


def t90(curves: np.ndarray, expert: float) -> np.ndarray:
    """Per seed: first iteration with return >= 0.9 expert, counted as budget + 1 if never
    (``toytree.levels.counted``: the convention of the module docstring, which means and
    ratios rely on)."""
    return counted(first_at_or_above(curves, 0.9 * expert), curves.shape[1] - 1)


def auc(curves: np.ndarray, expert: float) -> np.ndarray:
    return curves.mean(axis=1) / expert


def plateau(curves: np.ndarray) -> np.ndarray:
    tail = max(1, int(round(PLATEAU_FRACTION * curves.shape[1])))
    return curves[:, -tail:].mean(axis=1)


def show_t90(values: np.ndarray, budget: int, ci: bool = False) -> str:
    """mean +- std over the seeds that reach 90%, and with ``ci`` (when every seed does) the
    95% bootstrap interval of the mean over seeds."""
    never = values > budget
    if never.all():
        return f">{budget}"
    text = f"{values[~never].mean():.0f} +- {values[~never].std():.0f}"
    if ci and not never.any():
        text += " [{:.0f}, {:.0f}]".format(*stats.interval((values,), np.mean))
    return text + (f" ({never.sum()}/{len(values)} seeds >{budget})" if never.any() else "")


def show(values: np.ndarray, digits: int = 3, ci: bool = False) -> str:
    """mean +- std over seeds, and with ``ci`` the 95% bootstrap interval of the mean."""
    text = f"{values.mean():.{digits}f} +- {values.std():.{digits}f}"
    if ci:
        lo, hi = stats.interval((values,), np.mean)
        text += f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return text


def beats(a: np.ndarray, b: np.ndarray, lower_is_better: bool) -> bool:
    """Every seed of a beats every seed of b."""
    return bool(a.max() < b.min()) if lower_is_better else bool(a.min() > b.max())


class ClaimChecker:
    """Evaluates the claims on the curves of one ``python -m toytree figures`` run."""

    def __init__(self, curves: Curves) -> None:
        self.curves = curves
        tree = np.array(curves.experiment) == "tree"
        if not tree.any():
            raise UserError("the curves hold no tree-grid experiment")
        if not (np.array(curves.experiment) == "shaky").any():
            raise UserError("the curves hold no shaky-hands experiment")
        self.branchings = sorted(set(curves.branching[tree].tolist()))
        self.lrs = sorted(set(curves.policy_lr[tree].tolist()))
        self.expert = float(curves.depth[0])  # the demonstration's return is the depth
        self.budget = curves.returns.shape[1] - 1
        self.n_seeds = len(set(curves.seed.tolist()))

    def tree(self, b: int, lr: float, method: str) -> np.ndarray:
        found = self.curves.select(experiment="tree", branching=b, policy_lr=lr, method=method)
        if len(found) == 0:
            raise UserError(f"the curves lack tree runs of {method} at b={b}, eta_pi={lr:g}")
        return found

    def header(self) -> str:
        return (
            f"{self.n_seeds} seeds, {self.budget} iterations, expert return {self.expert:g}; "
            f"T90 = iterations to {0.9 * self.expert:g} (90% of the expert's return), "
            f"AUC = mean return / expert return; values are mean +- std over seeds "
            "[95% bootstrap interval of the mean over seeds, scipy's percentile bootstrap]"
        )

    def all(self) -> list[Claim]:
        return [self.claim_a(), self.claim_b(), self.claim_c(), self.claim_d()]

    def claim_a(self) -> Claim:
        lr = self.lrs[0]
        lines, ok = [], True
        for b in self.branchings:
            t = {m: t90(self.tree(b, lr, m), self.expert) for m in ("maxentirl", "erb", "erb+eqb")}
            ratio = t["erb"].mean() / t["erb+eqb"].mean()
            much = ratio >= MUCH_FASTER and beats(t["erb+eqb"], t["erb"], lower_is_better=True)
            faster = beats(t["erb"], t["maxentirl"], lower_is_better=True)
            ok &= much and faster
            lines.append(
                f"b={b}: T90 erb+eqb {show_t90(t['erb+eqb'], self.budget, ci=True)}, "
                f"erb {show_t90(t['erb'], self.budget, ci=True)}, "
                f"maxentirl {show_t90(t['maxentirl'], self.budget, ci=True)}; "
                f"T90 ratio erb / erb+eqb = {ratio:.2f} [{'ok' if much else 'no'}], "
                f"erb before maxentirl [{'ok' if faster else 'no'}]"
            )
        return Claim(
            "a",
            f"at eta_pi = {lr:g}, erb+eqb reaches the expert's return much faster than erb, "
            "and erb faster than maxentirl",
            f"T90(erb) / T90(erb+eqb) >= {MUCH_FASTER} with every erb+eqb seed before every erb "
            "seed, and every erb seed before every maxentirl seed, at every branching",
            tuple(lines),
            ok,
        )

    def claim_b(self) -> Claim:
        lines, ok = [], True
        for b in self.branchings:
            gaps, ratios = [], []
            for lr in self.lrs:
                eqb, erb = self.tree(b, lr, "erb+eqb"), self.tree(b, lr, "erb")
                gaps.append(auc(eqb, self.expert) - auc(erb, self.expert))
                ratios.append(t90(erb, self.expert).mean() / t90(eqb, self.expert).mean())
            means = [g.mean() for g in gaps]
            shrinks = means[0] > 0 and all(x > y for x, y in zip(means, means[1:], strict=False))
            ok &= shrinks
            lines.append(
                f"b={b}: AUC(erb+eqb) - AUC(erb) at eta_pi "
                + ", ".join(
                    f"{lr:g}: {show(g, ci=True)}" for lr, g in zip(self.lrs, gaps, strict=True)
                )
                + f" [{'shrinks' if shrinks else 'does not shrink'}]"
            )
            lines.append(
                "       (T90 ratio erb / erb+eqb: "
                + ", ".join(f"{lr:g}: {r:.2f}" for lr, r in zip(self.lrs, ratios, strict=True))
                + ")"
            )
        return Claim(
            "b",
            "as eta_pi grows to its largest value, the advantage of erb+eqb over erb shrinks",
            "the mean AUC gap erb+eqb - erb is positive at the smallest eta_pi and decreases "
            "strictly to the largest, at every branching",
            tuple(lines),
            ok,
        )

    def claim_c(self) -> Claim:
        small, large = self.branchings[0], self.branchings[-1]
        lines, ok = [], len(self.branchings) > 1
        for method in ("erb", "erb+eqb"):
            gains = {}
            for b in (small, large):
                base = [auc(self.tree(b, lr, "maxentirl"), self.expert).mean() for lr in self.lrs]
                mine = [auc(self.tree(b, lr, method), self.expert).mean() for lr in self.lrs]
                gains[b] = np.subtract(mine, base)
            larger = gains[large].mean() > gains[small].mean()
            ok &= larger
            lines.append(
                f"{method} - maxentirl, AUC gain averaged over eta_pi: b={small} "
                f"{gains[small].mean():.3f}, b={large} {gains[large].mean():.3f} "
                f"[{'larger' if larger else 'not larger'}]; per eta_pi "
                + ", ".join(
                    f"{lr:g}: {gains[small][k]:.3f} vs {gains[large][k]:.3f}"
                    for k, lr in enumerate(self.lrs)
                )
            )
        return Claim(
            "c",
            f"the gains over maxentirl are larger at branching {large} than at {small}",
            "for erb and for erb+eqb, the AUC gain over maxentirl averaged over the eta_pi "
            "grid is larger at the larger branching",
            tuple(lines),
            ok,
        )

    def claim_d(self) -> Claim:
        level = {
            m: plateau(self.curves.select(experiment="shaky", method=m))
            for m in ("bc", "maxentirl", "erb", "erb+eqb")
        }
        if any(len(v) == 0 for v in level.values()):
            raise UserError("the curves lack some shaky-hands methods")
        below = {m: beats(level["bc"], level[m], lower_is_better=True) for m in ("erb", "erb+eqb")}
        line = ", ".join(f"{m} {show(v, 2, ci=True)}" for m, v in level.items())
        return Claim(
            "d",
            "under shaky hands, bc plateaus below erb and erb+eqb",
            f"plateau = mean return over the last {PLATEAU_FRACTION:.0%} of iterations; every "
            "bc seed below every erb seed and every erb+eqb seed",
            (
                f"plateau: {line}; bc below erb [{'ok' if below['erb'] else 'no'}], "
                f"below erb+eqb [{'ok' if below['erb+eqb'] else 'no'}]",
            ),
            all(below.values()),
        )


def claims_report(curves: Curves, source: str) -> str:
    checker = ClaimChecker(curves)
    claims = checker.all()
    passed = sum(c.passed for c in claims)
    parts = [f"toytree claims from {source}", checker.header(), ""]
    parts += [c.report() + "\n" for c in claims]
    parts.append(f"{passed} of {len(claims)} claims PASS")
    return "\n".join(parts)
