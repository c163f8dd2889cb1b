"""Reading back the toy's committed results of the paper's reproduction, and quoting costs.

The notebook ``notebooks/07_paper_reproduced`` shows every figure and table of the paper that
this repository reproduces, from the committed files under ``results/``, beside the paper's own
numbers where the repository quotes them, and can recompute each one. The files are plain text
written by the package's commands; the functions here turn the toy's back into numbers:

- ``parse_claims``: ``results/toytree/claims.txt`` (``python -m toytree claims``);
- ``parse_diagnosis``: the returns in ``results/toytree/shaky_hands_diagnosis.txt``
  (``python diagnostics/shaky_hands.py``);
- ``tree_grid`` and ``tree_grid_table``: the toy grid's T90 and AUC per seed, the claims
  report's measures; ``curves_difference``: how far recomputed curves are from committed ones;
- ``documented``: the clause of a text file that states a cost, to quote it with its source,
  ``markdown_table``: rows as a Markdown table, and ``recompute_note``: a recompute cell's
  command lines and costs, as Markdown.

The MuJoCo studies are read back by ``mujoco_exp.studies``; this module never imports
``mujoco_exp``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only
    from toytree.experiments import Curves


# --------------------------------------------------------------------------------------------
# The toy's claims report and the shaky-hands diagnosis
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ClaimLine:
    """One claim of ``claims.txt``: the paper's statement, the rule that checks it, the
    measured lines and the verdict."""

    key: str
    statement: str
    rule: str
    measured: tuple[str, ...]
    passed: bool


@dataclass(frozen=True)
class ClaimsFile:
    """``claims.txt`` read back: its source line, its header and its claims."""

    source: str
    header: str
    claims: tuple[ClaimLine, ...]
    passed: int
    total: int


_CLAIM_START = re.compile(r"^\((\w+)\) (.+)$")
_CLAIMS_SUMMARY = re.compile(r"^(\d+) of (\d+) claims PASS$")


def parse_claims(text: str) -> ClaimsFile:
    """Read the text ``python -m toytree claims`` prints and saves (``claims_report``).

    Raises ``ValueError`` when the text is not such a report, or when its last line's count of
    passed claims disagrees with the verdicts above it.
    """
    lines = text.strip("\n").splitlines()
    if len(lines) < 3 or not lines[0].startswith("toytree claims from "):
        raise ValueError("not a toytree claims report (its first line names the curves)")
    source, header = lines[0].removeprefix("toytree claims from "), lines[1]
    summary = _CLAIMS_SUMMARY.match(lines[-1].strip())
    if summary is None:
        raise ValueError(f"the claims report ends without its summary line: {lines[-1]!r}")
    claims: list[ClaimLine] = []
    current: dict[str, Any] | None = None
    for line in lines[2:-1]:
        start = _CLAIM_START.match(line)
        body = line.strip()
        if start:
            current = {"key": start[1], "statement": start[2], "rule": "", "measured": []}
        elif current is None or not body:
            continue
        elif body.startswith("rule: "):
            current["rule"] = body.removeprefix("rule: ")
        elif body in ("-> PASS", "-> FAIL"):
            claims.append(
                ClaimLine(
                    current["key"],
                    current["statement"],
                    current["rule"],
                    tuple(current["measured"]),
                    body == "-> PASS",
                )
            )
            current = None
        else:
            current["measured"].append(body)
    passed, total = int(summary[1]), int(summary[2])
    if total != len(claims) or passed != sum(c.passed for c in claims):
        raise ValueError(
            f"the summary says {passed} of {total} claims PASS, the verdicts say "
            f"{sum(c.passed for c in claims)} of {len(claims)}"
        )
    return ClaimsFile(source, header, tuple(claims), passed, total)


_DIAGNOSIS_RETURNS = re.compile(
    r"^(\S+): true return (-?[\d.]+) at iteration (\d+), (-?[\d.]+) at (\d+)$"
)


def parse_diagnosis(text: str) -> tuple[str, dict[str, dict[int, float]]]:
    """The settings line of ``diagnostics/shaky_hands.py``'s output and, per method, its true
    return at the iterations the script prints ({iteration: return})."""
    lines = text.strip("\n").splitlines()
    if not lines:
        raise ValueError("the diagnosis is empty")
    returns: dict[str, dict[int, float]] = {}
    for line in lines[1:]:
        found = _DIAGNOSIS_RETURNS.match(line.strip())
        if found:
            returns[found[1]] = {int(found[3]): float(found[2]), int(found[5]): float(found[4])}
    if not returns:
        raise ValueError("the diagnosis holds no 'METHOD: true return ...' line")
    return lines[0], returns


_DIAGNOSIS_OPTIMUM = re.compile(
    r"^soft optimum at alpha ([\d.e-]+), last path node: "
    r"Q\(left, into the leaf\) (-?[\d.]+), Q\(up\) (-?[\d.]+), pi\(left\) ([\d.]+)$"
)


def parse_diagnosis_optima(text: str) -> dict[str, dict[float, tuple[float, float]]]:
    """Per method of ``diagnostics/shaky_hands.py``'s output, the soft-optimal Q values under
    its learned reward at the last path node, by entropy weight: {alpha: (Q(left, into the
    leaf), Q(up))}. Methods without such lines (BC has no reward) are left out."""
    optima: dict[str, dict[float, tuple[float, float]]] = {}
    method = None
    for line in text.strip("\n").splitlines()[1:]:
        found = _DIAGNOSIS_RETURNS.match(line.strip())
        if found:
            method = found[1]
            continue
        found = _DIAGNOSIS_OPTIMUM.match(line.strip())
        if found:
            if method is None:
                raise ValueError("a 'soft optimum' line before any 'METHOD: true return' line")
            optima.setdefault(method, {})[float(found[1])] = (float(found[2]), float(found[3]))
    if not optima:
        raise ValueError("the diagnosis holds no 'soft optimum at alpha ...' line")
    return optima


def tree_grid(curves: Curves) -> dict[tuple[int, float], dict[str, dict[str, np.ndarray]]]:
    """The tree experiment of ``curves`` by grid point (branching, then eta_pi from the largest,
    the figure's order) and method: ``t90`` and ``auc`` per seed, as ``toytree.claims``
    measures them for the claims report."""
    from toytree.claims import auc, t90

    tree = np.array(curves.experiment) == "tree"
    expert = float(curves.depth[0])  # the demonstration's return is the tree's depth
    methods = list(dict.fromkeys(np.array(curves.method)[tree].tolist()))
    grid = {}
    for b in sorted(set(curves.branching[tree].tolist())):
        for lr in sorted(set(curves.policy_lr[tree].tolist()), reverse=True):
            grid[(b, lr)] = {}
            for m in methods:
                runs = curves.select(experiment="tree", branching=b, policy_lr=lr, method=m)
                if len(runs):
                    grid[(b, lr)][m] = {"t90": t90(runs, expert), "auc": auc(runs, expert)}
    return grid


def tree_grid_table(
    grid: dict[tuple[int, float], dict[str, dict[str, np.ndarray]]],
    budget: int,
    labels: dict[str, str] | None = None,
) -> str:
    """``tree_grid`` as a Markdown table: per grid point each method's T90 (mean +- std over
    seeds, ">budget" where no seed gets there) and mean AUC, and the method with the largest
    AUC."""
    from toytree.claims import show_t90

    labels = labels or {}
    methods = list(next(iter(grid.values())))
    rows = []
    for (b, lr), cell in grid.items():
        ahead = max(cell, key=lambda m: cell[m]["auc"].mean())
        rows.append(
            [b, f"{lr:g}"]
            + [show_t90(cell[m]["t90"], budget) for m in methods]
            + [f"{cell[m]['auc'].mean():.3f}" for m in methods]
            + [labels.get(ahead, ahead)]
        )
    names = [labels.get(m, m) for m in methods]
    header = ["b", "eta_pi", *(f"T90 {n}" for n in names), *(f"AUC {n}" for n in names)]
    return markdown_table([*header, "largest AUC"], rows)


def curves_difference(ours: Curves, committed: Curves) -> float:
    """The largest absolute difference between each of ``ours`` and the committed curve of the
    same experiment, branching, depth, shaky, eta_pi, method and seed (curves.csv keeps six
    decimals, so a bit-identical rerun differs by at most 5e-7); NaN when one is missing or
    their lengths differ."""
    largest = 0.0
    for k in range(len(ours.seed)):
        match = committed.select(
            experiment=ours.experiment[k],
            branching=int(ours.branching[k]),
            depth=int(ours.depth[k]),
            shaky=float(ours.shaky[k]),
            policy_lr=float(ours.policy_lr[k]),
            method=ours.method[k],
            seed=int(ours.seed[k]),
        )
        if len(match) != 1 or match.shape[1] != ours.returns.shape[1]:
            return math.nan
        largest = max(largest, float(abs(match[0] - ours.returns[k]).max()))
    return largest


# --------------------------------------------------------------------------------------------
# Quoting documented costs, and the notebook's tables
# --------------------------------------------------------------------------------------------


_SENTENCE_BREAK = re.compile(r"(?<=[.!?])\s+(?=[A-Z`(])")


def documented(path: Path, phrase: str) -> str:
    """The clause of a text file (Markdown or a docstring) that contains ``phrase``, its line
    breaks joined: the sentence around it, cut at the semicolons on either side.

    Raises ``ValueError`` when the file does not contain the phrase (a documented cost that was
    reworded must be found again, not quoted stale)."""
    for paragraph in re.split(r"\n\s*\n", Path(path).read_text()):
        flat = " ".join(paragraph.split())
        sentences = [s for s in _SENTENCE_BREAK.split(flat) if phrase in s]
        if phrase not in flat:
            continue
        sentence = sentences[0] if sentences else flat  # a phrase across a sentence break
        clause = next((c for c in sentence.split("; ") if phrase in c), sentence)
        return clause.removesuffix('"""').strip()
    raise ValueError(f"{path} does not contain {phrase!r}")


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A Markdown table (cells shown with ``str``; a ``|`` inside a cell is escaped)."""

    def cells(values: Sequence[Any]) -> str:
        return "| " + " | ".join(str(v).replace("|", "\\|") for v in values) + " |"

    return "\n".join([cells(header), cells(["---"] * len(header)), *map(cells, rows)])


def recompute_note(commands: Sequence[str], costs: Sequence[tuple[str, str]]) -> str:
    """Markdown for a recompute cell: the command lines that do the same from a terminal, and
    each cost as (where it comes from, what it says)."""
    lines = ["Command line, from the repository's root:", "", "```bash", *commands, "```", ""]
    lines += [f"- cost, {source}: {text}" for source, text in costs]
    return "\n".join(lines)
