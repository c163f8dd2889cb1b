"""The MuJoCo studies under ``results/mujoco/`` read back, and their runs rerun.

The notebook ``notebooks/07_paper_reproduced`` sets the committed MuJoCo runs beside the
paper's numbers and can rerun them; the functions here read what the package's commands wrote:

- ``study_status`` and ``queued_runs``: which studies under ``results/mujoco/`` hold runs, and
  which of their queued runs (``queue.txt``, read as ``queue/queue.sh`` reads it)
  have not run yet; ``status_rows``: that as a table; ``committed_seconds``: what
  the committed runs cost, from the ``iteration_s`` column their ``metrics.csv`` files record;
- ``rerun_configs``: the committed runs' ``config.json`` files as ``IRLConfig`` tasks writing
  to new folders (``SMOKE_IRL`` shrinks them to the smallest run), and ``irl_command``: the
  command line of such a task.

Importing this module loads neither torch nor gymnasium: its functions import
``mujoco_exp.results`` (through ``toytree``, gymnasium) and ``mujoco_exp.config`` when called.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # annotations only: mujoco_exp.config loads gymnasium (through toytree)
    from mujoco_exp.config import IRLConfig

QUEUE_DEFAULT_ITERATIONS = 20  # queue/queue.sh's ITERATIONS when none is given

# The smallest IRL run, the one the command-line tests use (tests/helpers/tiny_runs.py): a rerun
# at this size checks the code path in seconds; its numbers mean nothing.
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
# MuJoCo studies: what has run, what is queued, what it cost
# --------------------------------------------------------------------------------------------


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
    """The runs of a ``queue.txt`` as ``queue/queue.sh`` reads them: lines that do not
    start with ``#``, each ``NAME SEED [FLAGS]``, writing ``FOLDER/NAME/seedSEED`` beside the
    queue, for ``--iterations N`` among the flags or ``default_iterations``."""
    from mujoco_exp.results import metrics_rows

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
    from mujoco_exp.results import metrics_rows

    studies = []
    for folder in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        with_results = sum(metrics_rows(m.parent) > 0 for m in folder.rglob("metrics.csv"))
        queue = folder / "queue.txt"
        queued = tuple(queued_runs(queue)) if queue.exists() else ()
        if with_results or queued:
            studies.append(Study(folder.name, folder, with_results, queued))
    return studies


def status_rows(studies: list[Study], seconds_per_iteration: float) -> list[list]:
    """Per study: its name, run folders with results, queued runs, queued runs not run yet,
    queued iterations to go, the core-hours they cost at ``seconds_per_iteration`` ("-" for
    none), and a status: "run (no queue)", "**not run yet**" (a queue and no result), the
    number of queued runs not run yet, "queue started", or "done" (every queued run finished)."""
    rows = []
    for s in studies:
        to_go = sum(r.iterations - r.rows for r in s.queued if r.status != "done")
        if not s.queued:
            status = "run (no queue)"
        elif not s.runs_with_results:
            status = "**not run yet**"
        elif not to_go:
            status = "done"
        else:
            status = f"{len(s.not_run)} queued runs not run yet" if s.not_run else "queue started"
        hours = f"{to_go * seconds_per_iteration / 3600:.1f}" if to_go else "-"
        rows.append(
            [s.name, s.runs_with_results, len(s.queued), len(s.not_run), to_go, hours, status]
        )
    return rows


def studies_not_run(studies: list[Study]) -> list[str]:
    """The names of the studies with a queue and no run with a finished iteration."""
    return [s.name for s in studies if s.queued and not s.runs_with_results]


def holds_irl_runs(folder: Path) -> bool:
    """Whether ``folder`` holds an IRL run with a finished iteration (a study of transfer runs
    alone, ``mujoco_exp.transfer``, holds none)."""
    from mujoco_exp.results import metrics_rows

    for config in Path(folder).rglob("config.json"):
        try:
            kind = json.loads(config.read_text()).get("kind")
        except (OSError, ValueError, AttributeError):
            continue
        if kind == "irl" and metrics_rows(config.parent) > 0:
            return True
    return False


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
# Rerunning committed MuJoCo runs
# --------------------------------------------------------------------------------------------

# Fields a config.json written before the option existed lacks, and the value those runs used
# (the option's default where it kept the old behaviour; ``mujoco_exp.results.method_name``
# reads a missing reward_net the same way), and for f-IRL's objectives, which MaxEntIRL runs
# lack since they train no discriminator, the discriminator those runs used.
OLD_RUN_VALUES = {"reward_net": "mlp"}
OLD_FIRL_RUN_VALUES = {"disc_net": "relu"}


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
    used (``OLD_RUN_VALUES``, ``OLD_FIRL_RUN_VALUES``); what changed in the code itself (see
    each study's README) a rerun cannot undo.
    """
    from mujoco_exp.config import IRLConfig
    from mujoco_exp.results import find_runs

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
        old = dict(OLD_RUN_VALUES)
        if fields["objective"] != "maxentirl":
            old.update(OLD_FIRL_RUN_VALUES)
        fields = {**old, **fields, **changes, "out": str(out / relative)}
        if not Path(fields["demos"]).is_absolute():
            fields["demos"] = str(root / fields["demos"])
        tasks.append(IRLConfig(**fields))
    return tasks


def irl_command(config: Any, root: Path | None = None) -> str:
    """The ``python -m mujoco_exp irl`` command line of an ``IRLConfig``: every option that
    differs from its default (``--flag`` / ``--no-flag`` for a bool), then ``--out``; paths
    under ``root`` are shown relative to it (the command runs from the repository's root)."""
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
