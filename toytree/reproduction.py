"""Reading back the committed results of the paper's reproduction, and rerunning them.

The notebook ``notebooks/07_paper_reproduced`` shows every figure and table of the paper that
this repository reproduces, from the committed files under ``results/``, beside the paper's own
numbers where the repository quotes them, and can recompute each one. The files are plain text
written by the package's commands; the functions here turn them back into numbers:

- ``parse_claims``: ``results/toytree/claims.txt`` (``python -m toytree claims``);
- ``parse_diagnosis``: the returns in ``results/toytree/shaky_hands_diagnosis.txt``
  (``python diagnostics/shaky_hands.py``);
- ``paper_iterations``: the paper's iterations to 50 / 70 / 90% of the expert
  (``mujoco_exp.headline``'s copy of its tables) as ``Iterations``, which also orders
  censored counts ("> 60") such as ours;
- ``study_status`` and ``queued_runs``: which MuJoCo studies under ``results/mujoco/`` hold
  runs, and which of their queued runs (``queue.txt``, read as ``results/mujoco/queue.sh``
  reads it) have not run yet; ``committed_seconds``: what the committed runs cost, from the
  ``iteration_s`` column their ``metrics.csv`` files record;
- ``documented``: the clause of a text file that states a cost, to quote it with its source,
  and ``recompute_note``: a recompute cell's command lines and costs, as Markdown;
- ``tree_grid`` and ``tree_grid_table``: the toy grid's T90 and AUC per seed, the claims
  report's measures; ``curves_difference``: how far recomputed curves are from committed ones;
- ``rerun_configs``: the committed runs' ``config.json`` files as ``IRLConfig`` tasks writing
  to new folders, and ``irl_command``: the command line of such a task. The toy's functions
  never import ``mujoco_exp``; ``paper_iterations`` and ``rerun_configs`` do, when called.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only: the toy never needs mujoco_exp
    from mujoco_exp.config import IRLConfig
    from toytree.experiments import Curves

QUEUE_DEFAULT_ITERATIONS = 20  # results/mujoco/queue.sh's ITERATIONS when none is given

# The smallest IRL run, the one the command-line tests use (tests/tiny_runs.py): a rerun at this
# size checks the code path in seconds; its numbers mean nothing.
SMOKE_IRL = {
    "expert_episodes": 1,
    "iterations": 1,
    "sac_steps": 40,
    "random_steps": 20,
    "batch_size": 16,
    "hidden": 16,
    "learner_episodes": 1,
    "horizon": 10,
    "eval_episodes": 1,
    "device": "cpu",
}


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
# Iterations to a level, the paper's and ours
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Iterations:
    """Iterations until a level is reached: ``value`` itself, or with ``censored`` only "more
    than ``value``" (the level was not reached in the ``value`` iterations run), shown
    ``> value`` as the paper's tables and ``mujoco_exp.report`` show it."""

    value: float
    censored: bool = False

    @classmethod
    def from_first(cls, first: float, last: int) -> Iterations:
        """From a first iteration at the level (NaN: never, within ``last`` iterations)."""
        return cls(float(last), True) if math.isnan(first) else cls(float(first))

    def as_first(self) -> float:
        """The first iteration at the level, NaN when censored (``mujoco_exp.report``'s
        convention, e.g. for ``speedup``)."""
        return math.nan if self.censored else self.value

    def ahead_of(self, other: Iterations) -> bool | None:
        """True when this count is certainly smaller than ``other`` (fewer iterations: ahead),
        False when certainly larger, None when the two cannot be told apart (equal, or censored
        where the other is not known to be smaller or larger)."""
        if not self.censored and not other.censored:
            return None if self.value == other.value else self.value < other.value
        if not self.censored:  # other > other.value
            return True if self.value <= other.value else None
        if not other.censored:
            behind = other.ahead_of(self)
            return None if behind is None else not behind
        return None

    def __str__(self) -> str:
        return f"> {self.value:g}" if self.censored else f"{self.value:g}"


def paper_iterations(env: str) -> dict[str, dict[float, Iterations]]:
    """The paper's iterations to each level of ``mujoco_exp.report.LEVELS`` on ``env``'s task,
    by bootstrap ("none", "erb", "erb+eqb": MaxEntIRL alone, with ERB, with ERB+EQB), as
    ``mujoco_exp.headline`` holds its Tables 2-4; "> N" where the paper says so. Empty for a
    task the paper did not run."""
    from mujoco_exp.headline import PAPER_CENSORED, PAPER_ITERATIONS, task_of
    from mujoco_exp.report import LEVELS

    task = task_of(env)
    return {
        bootstrap: {
            level: Iterations(float(PAPER_CENSORED[(task, bootstrap)]), censored=True)
            if math.isinf(value)
            else Iterations(float(value))
            for level, value in zip(LEVELS, values, strict=True)
        }
        for bootstrap, values in PAPER_ITERATIONS.get(task, {}).items()
    }


# --------------------------------------------------------------------------------------------
# MuJoCo studies: what has run, what is queued, what it cost
# --------------------------------------------------------------------------------------------


def metrics_rows(run: Path) -> int:
    """Rows (finished iterations) in a run folder's metrics.csv; 0 when there is none."""
    path = Path(run) / "metrics.csv"
    if not path.exists():
        return 0
    with open(path, newline="") as f:
        return max(sum(1 for _ in f) - 1, 0)


@dataclass(frozen=True)
class QueuedRun:
    """One line of a study's ``queue.txt`` (``NAME SEED FLAGS``) and how far it has run."""

    name: str
    seed: int
    iterations: int
    rows: int

    @property
    def status(self) -> str:
        """ "done", "partial" (some iterations written) or "not run yet"."""
        if self.rows >= self.iterations:
            return "done"
        return "partial" if self.rows else "not run yet"


def queued_runs(queue: Path, default_iterations: int = QUEUE_DEFAULT_ITERATIONS) -> list[QueuedRun]:
    """The runs of a ``queue.txt`` as ``results/mujoco/queue.sh`` reads them: lines that do not
    start with ``#``, each ``NAME SEED [FLAGS]``, writing ``FOLDER/NAME/seedSEED`` beside the
    queue, for ``--iterations N`` among the flags or ``default_iterations``."""
    queue = Path(queue)
    runs = []
    for line in queue.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, seed, *flags = line.split()
        iterations = default_iterations
        if "--iterations" in flags[:-1]:
            iterations = int(flags[flags.index("--iterations") + 1])
        rows = metrics_rows(queue.parent / name / f"seed{seed}")
        runs.append(QueuedRun(name, int(seed), iterations, rows))
    return runs


@dataclass(frozen=True)
class Study:
    """A folder of ``results/mujoco/``: how many run folders hold results, and its queue."""

    name: str
    path: Path
    runs_with_results: int
    queued: tuple[QueuedRun, ...]

    @property
    def not_run(self) -> list[QueuedRun]:
        """The queued runs that have not written an iteration yet."""
        return [r for r in self.queued if r.status == "not run yet"]


def study_status(root: Path) -> list[Study]:
    """Every folder of ``root`` (``results/mujoco``) that holds runs or a ``queue.txt``, by
    name: its run folders with at least one finished iteration, and its queued runs."""
    studies = []
    for folder in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        with_results = sum(metrics_rows(m.parent) > 0 for m in folder.rglob("metrics.csv"))
        queue = folder / "queue.txt"
        queued = tuple(queued_runs(queue)) if queue.exists() else ()
        if with_results or queued:
            studies.append(Study(folder.name, folder, with_results, queued))
    return studies


def committed_seconds(folder: Path) -> tuple[float, int, int]:
    """(seconds, iterations, runs): the wall time the runs under ``folder`` recorded for their
    iterations (metrics.csv's ``iteration_s``, one core each), summed."""
    seconds, iterations, runs = 0.0, 0, 0
    for path in sorted(Path(folder).rglob("metrics.csv")):
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows or "iteration_s" not in rows[0]:
            continue
        runs += 1
        for row in rows:
            try:
                value = float(row["iteration_s"])
            except (TypeError, ValueError):  # a row being written as it is read
                continue
            seconds += value
            iterations += 1
    return seconds, iterations, runs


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


def irl_command(config: Any, root: Path | None = None) -> str:
    """The ``python -m mujoco_exp irl`` command line of an ``IRLConfig``: every option that
    differs from its default (``--flag`` / ``--no-flag`` for a bool), then ``--out``; paths
    under ``root`` are shown relative to it (the command runs from the repository's root)."""
    import dataclasses

    prefix = f"{Path(root)}/" if root is not None else None

    flags = []
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if f.name == "out" or value == f.default:
            continue
        name = f.name.replace("_", "-")
        if prefix and isinstance(value, str):
            value = value.removeprefix(prefix)
        if isinstance(value, bool):
            flags.append(f"--{name}" if value else f"--no-{name}")
        else:
            flags.append(f"--{name} {value:g}" if isinstance(value, float) else f"--{name} {value}")
    out = config.out.removeprefix(prefix) if prefix else config.out
    return " ".join(["python -m mujoco_exp irl", *flags, f"--out {out}"])


def recompute_note(commands: Sequence[str], costs: Sequence[tuple[str, str]]) -> str:
    """Markdown for a recompute cell: the command lines that do the same from a terminal, and
    each cost as (where it comes from, what it says)."""
    lines = ["Command line, from the repository's root:", "", "```bash", *commands, "```", ""]
    lines += [f"- cost, {source}: {text}" for source, text in costs]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Rerunning committed MuJoCo runs
# --------------------------------------------------------------------------------------------

# Fields a config.json written before the option existed lacks, and the value those runs used
# (the option's default where it kept the old behaviour; ``mujoco_exp.report.method_name``
# reads a missing reward_net the same way).
OLD_RUN_VALUES = {"reward_net": "mlp"}


def rerun_configs(
    study: Path,
    out: Path,
    root: Path,
    variants: Collection[str] | None = None,
    seeds: Collection[int] | None = None,
    **changes: Any,
) -> list[IRLConfig]:
    """Each committed IRL run under ``study`` as an ``IRLConfig`` that writes to the same
    relative folder under ``out``, with ``changes`` applied (e.g. ``SMOKE_IRL``).

    ``variants`` keeps only the runs whose first folder under ``study`` is named there, and
    ``seeds`` only those seeds. A relative ``demos`` path is taken from ``root`` (the
    repository's root, where the runs were started). Options a run predates get the value it
    used (``OLD_RUN_VALUES``); what changed in the code itself (see each study's README) a
    rerun cannot undo.
    """
    from mujoco_exp.config import IRLConfig
    from mujoco_exp.report import find_runs

    study, out, root = Path(study), Path(out), Path(root)
    tasks = []
    for run in find_runs([str(study)]):
        relative = run.relative_to(study)
        fields = json.loads((run / "config.json").read_text())
        if variants is not None and relative.parts[0] not in variants:
            continue
        if seeds is not None and fields["seed"] not in seeds:
            continue
        fields.pop("kind", None)
        fields = {**OLD_RUN_VALUES, **fields, **changes, "out": str(out / relative)}
        if not Path(fields["demos"]).is_absolute():
            fields["demos"] = str(root / fields["demos"])
        tasks.append(IRLConfig(**fields))
    return tasks
