"""The one reader of committed MuJoCo results: run folders, groups of runs, first iterations at a
level, and the paper's numbers beside them.

- ``find_runs`` and ``split_finished``: the IRL run folders under some paths, and which of
  them hold all their configured iterations; ``metrics_rows``: a run's finished iterations.
- ``load_groups``: runs grouped by env and method (``method_name``: objective, bootstrap and
  every option that differs from the paper's method), each a ``Group`` of curves over seeds.
- ``first_reach``: the first iteration at which a curve reaches a level, NaN for never (the
  project's one "never reached", ``toytree.levels``), shown ``"> N"`` by ``fmt_iters``, where
  N is the iterations run; ``ahead_of`` orders two such counts; ``level_firsts``: a group's
  at each of ``LEVELS``.
- ``PAPER_ITERATIONS``, ``PAPER_EXPERT``, ``paper_iterations``: the paper's Tables 3, 1 and 4
  (iterations to 50, 70 and 90%), as the same (first, iterations run) pairs as ours, and its
  Table 2 (the demonstrations' average return).

The expert level is the demonstrations' average return, as in the paper, whose levels are
shares of its "Average Demonstration Performance" (Table 2); the expert's return in a fresh
deterministic evaluation is read beside it. Importing this module loads neither torch nor
matplotlib (``mujoco_exp.figures`` draws); ``mujoco_exp.studies``, which imports it when
called, stays lighter still.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mujoco_exp.csvrows import complete_rows
from toytree.bootstrapping import BOOTSTRAPS
from toytree.errors import UserError
from toytree.levels import first_at_or_above

LEVELS = (0.5, 0.7, 0.9)
FINAL_WINDOW = 5  # iterations averaged for the "where does it end" tables
BASELINE = "none"
RUN_KEYS = ("env", "seed", "objective", "bootstrap")  # what every IRL config.json holds
STOPPED_FILE = "stopped.json"  # what a divergence guard leaves in a run folder it stops
# The two expert returns in a demo file's metadata: the demonstrations' own average return,
# which the paper's levels are shares of (its "Average Demonstration Performance", Table 2),
# and a separate evaluation of the expert's deterministic policy on fresh episodes.
DEMO_RETURN = "demo_return_mean"
EVALUATED_RETURN = "expert_det_return_mean"

# Iterations to recover 50 / 70 / 90% of the expert return, MaxEntIRL and its recipes on the
# v2 tasks (the paper's Tables 3, 1 and 4); NaN where it says "> N", with N in PAPER_RUN.
NEVER = math.nan
PAPER_ITERATIONS: dict[str, dict[str, tuple[float, float, float]]] = {
    "Hopper": {"none": (84, 126, NEVER), "erb": (41, 83, 140), "erb+eqb": (4, 7, 19)},
    "HalfCheetah": {"none": (190, 245, 331), "erb": (183, 234, 299), "erb+eqb": (80, 115, 180)},
    "Walker2d": {"none": (221, 296, NEVER), "erb": (134, 160, 207), "erb+eqb": (56, 88, 98)},
    "Ant": {"none": (201, 242, NEVER), "erb": (114, 129, 165), "erb+eqb": (75, 93, 121)},
}
# The N of the paper's "> N" cells: the iterations it ran those methods.
PAPER_RUN = {("Hopper", "none"): 200, ("Walker2d", "none"): 438, ("Ant", "none"): 284}
# The paper's expert returns (its demonstrations' average return, v2 tasks: Table 2).
PAPER_EXPERT = {"Hopper": 3497.89, "HalfCheetah": 12559.94, "Walker2d": 5283.72, "Ant": 5928.87}


@dataclass
class Group:
    env: str
    method: str
    bootstrap: str
    seeds: list[int]
    det: np.ndarray  # (seeds, iterations), cut to the shortest run
    stoch: np.ndarray
    expert: float  # the demonstrations' average return: the level that shares are shares of
    metrics: dict[str, np.ndarray]  # every other numeric metrics.csv column; NaN where absent
    setting: tuple[str, ...] = ()  # ``setting_tags`` of its runs
    left_out: tuple[str, ...] = ()  # its runs still going, left out beside finished ones
    expert_evaluated: float = float("nan")  # the expert's fresh deterministic evaluation


def warn(message: str) -> None:
    """One warning line on stderr: a malformed folder is skipped, the report goes on."""
    print(f"mujoco_exp: warning: {message}", file=sys.stderr)


def expert_return(path: str | Path, key: str = DEMO_RETURN) -> float | None:
    """The expert return ``key`` (``DEMO_RETURN`` or ``EVALUATED_RETURN``) in a demo file's
    metadata (``NAME.json`` beside ``NAME.npz``; either path may be given). None when absent."""
    meta = Path(path).with_suffix(".json")
    try:
        return float(json.loads(meta.read_text())[key])
    except (OSError, ValueError, KeyError, TypeError):  # TypeError: a .json that is a list
        return None


def metrics_rows(run: Path) -> int:
    """Rows (finished iterations) in a run folder's metrics.csv; 0 when there is none. A last
    row without its line end (its writer was killed) is no finished iteration."""
    return len(complete_rows(Path(run) / "metrics.csv"))


def find_runs(paths: list[str]) -> list[Path]:
    """IRL run folders among ``paths`` (each a run folder or a folder holding run folders).
    A config.json that is unreadable, not a JSON object or lacks ``RUN_KEYS`` (a stray or
    truncated file) is skipped with one warning line naming it."""
    runs = []
    for p in map(Path, paths):
        if not p.exists():
            raise UserError(f"{p} does not exist")
        for cfg in sorted(
            [p / "config.json"] if (p / "config.json").exists() else p.rglob("config.json")
        ):
            try:
                config = json.loads(cfg.read_text())
            except (OSError, ValueError) as e:
                warn(f"skipping {cfg.parent}: its config.json is unreadable ({e})")
                continue
            if not isinstance(config, dict):
                warn(f"skipping {cfg.parent}: its config.json is not a JSON object")
                continue
            if config.get("kind") != "irl":
                continue  # another command's run
            if missing := [k for k in RUN_KEYS if k not in config]:
                warn(f"skipping {cfg.parent}: its config.json lacks {', '.join(missing)}")
                continue
            runs.append(cfg.parent)
    if not runs:
        raise UserError(f"no IRL run folders under {' '.join(paths)}")
    return runs


def still_going(run: Path, config: dict, rows: int) -> bool:
    """A run with fewer ``rows`` than its configured iterations and no guard stop
    (``STOPPED_FILE``): one that a later session resumes from its committed checkpoint."""
    return rows < config.get("iterations", 0) and not (run / STOPPED_FILE).exists()


def split_finished(paths: list[str]) -> tuple[list[Path], list[str]]:
    """The IRL run folders under ``paths`` that hold all their configured iterations, and a
    line for each of the others: stopped by a guard (its ``STOPPED_FILE``), or still going."""
    finished, unfinished = [], []
    for run in find_runs(paths):
        config = json.loads((run / "config.json").read_text())
        wanted, done = config.get("iterations", 0), metrics_rows(run)
        if (run / STOPPED_FILE).exists():
            reason = json.loads((run / STOPPED_FILE).read_text())["reason"]
            unfinished.append(f"- {run}: stopped after {done} of {wanted} iterations: {reason}")
        elif still_going(run, config, done):
            unfinished.append(f"- {run}: {done} of {wanted} iterations, not finished")
        else:
            finished.append(run)
    return finished, unfinished


def setting_tags(config: dict) -> list[str]:
    """The options of a run that change its inner loop whatever the bootstrap (a frozen reward,
    SAC's automatic temperature, the reward net, f-IRL's discriminator): a method is compared
    with a baseline of the same setting. A config without ``reward_net`` predates that option
    and used ``mlp``; an f-IRL config without ``disc_net`` used ``relu``."""
    tags = []
    if config.get("freeze_reward"):
        tags.append("frozen r")
    if config.get("auto_alpha"):
        tags.append("auto alpha")
    if config.get("reward_net", "mlp") != "firl":
        tags.append(f"r(s) {config.get('reward_net', 'mlp')}")
    if config["objective"] != "maxentirl" and config.get("disc_net", "relu") != "firl":
        tags.append(f"disc {config.get('disc_net', 'relu')}")
    return tags


def method_name(config: dict) -> str:
    """objective/bootstrap, then every option that differs from the paper's method: ``@F``
    for an ERB fraction, ``[...]`` for EQB ablations, then the ``setting_tags``."""
    # SQIL learns no reward, so its objective names nothing.
    name = (
        "sqil" if config["bootstrap"] == "sqil" else f"{config['objective']}/{config['bootstrap']}"
    )
    if config["bootstrap"] != "none" and config["expert_fraction"] != 0.5:
        name += f"@{config['expert_fraction']:g}"
    changes = []
    if config["bootstrap"] == "erb+eqb":
        if config.get("eqb_value", "soft-max") != "soft-max":
            changes.append(config["eqb_value"])
        if config.get("alpha_expert", 1.0) != 1.0:
            changes.append(f"alpha_E={config['alpha_expert']:g}")
        if config.get("eqb_without_next_action"):
            changes.append("no a'_E")
        if config.get("eqb_anneal", 0):
            changes.append(f"EQB annealed over {config['eqb_anneal']}")
        if config.get("actor_alpha_expert"):
            changes.append("actor alpha_E")
    if config.get("expert_fraction_decay", 0):
        final, decay = config["expert_fraction_final"], config["expert_fraction_decay"]
        changes.append(f"fraction to {final:g} over {decay}")
    if config.get("actor_rows", "all") != "all":
        changes.append(f"actor on {config['actor_rows']} rows")
    changes += setting_tags(config)
    return name + (f" [{', '.join(changes)}]" if changes else "")


def load_groups(
    paths: list[str], expert_override: float | None = None, iterations: int | None = None
) -> list[Group]:
    """Runs grouped by env and method, each group cut to its shortest run and, when
    ``iterations`` is given, to its first ``iterations`` iterations (a common budget).

    A run ``still_going`` is left out of a group that holds a finished one (finished or
    stopped by a guard), so that it does not cut their curves short; the group names it in
    ``left_out``. A group whose runs are all still going is cut to its shortest run."""
    if iterations is not None and iterations < 1:
        raise UserError(f"--iterations must be positive, got {iterations}")
    found: dict[tuple[str, str], list[tuple[int, dict, list[dict], Path]]] = {}
    for run in find_runs(paths):
        config = json.loads((run / "config.json").read_text())
        # No file or no row: a run that has not finished an iteration. A last row a killed
        # writer left without its line end is not one.
        rows = complete_rows(run / "metrics.csv")
        if rows and not {"det_return_mean", "stoch_return_mean"} <= set(rows[0]):
            warn(f"skipping {run}: its metrics.csv has no det_return_mean or stoch_return_mean")
            continue
        if rows:
            found.setdefault((config["env"], method_name(config)), []).append(
                (config["seed"], config, rows, run)
            )
    return [
        _group(env, method, members, expert_override, iterations)
        for (env, method), members in sorted(
            found.items(),
            key=lambda kv: (
                kv[0][0],
                kv[0][1].split("/")[0],
                BOOTSTRAPS.index(kv[1][0][1]["bootstrap"]),
                kv[0][1],
            ),
        )
    ]


def _group(
    env: str,
    method: str,
    members: list[tuple[int, dict, list[dict], Path]],
    expert_override: float | None,
    iterations: int | None,
) -> Group:
    """One method's runs as a ``Group`` (see ``load_groups``)."""
    # Runs carry a copy of their demos' metadata; older ones only the demos path.
    first_run, first_config = members[0][3], members[0][1]
    metadata = (first_run / "demos.json", first_config["demos"])
    expert = expert_override
    if expert is None:
        expert = next((v for v in map(expert_return, metadata) if v is not None), None)
    if expert is None:
        raise UserError(f"no demonstrations' return for {env}: pass --expert-return")
    evaluated = next(
        (v for m in metadata if (v := expert_return(m, EVALUATED_RETURN)) is not None),
        float("nan"),
    )
    going = [still_going(run, config, len(rows)) for _, config, rows, run in members]
    left_out = ()
    if not all(going):
        left_out = tuple(
            f"{run}: {len(rows)} of {config.get('iterations')} iterations, still going"
            for (_, config, rows, run), g in zip(members, going, strict=True)
            if g
        )
        members = [m for m, g in zip(members, going, strict=True) if not g]
    n = min(len(rows) for _, _, rows, _ in members)
    if iterations is not None:
        n = min(n, iterations)
    columns = {k for _, _, rows, _ in members for k in rows[0]}
    curves = {
        k: np.array([[_number(r.get(k)) for r in rows[:n]] for _, _, rows, _ in members])
        for k in sorted(columns)
    }
    return Group(
        env,
        method,
        members[0][1]["bootstrap"],
        [s for s, _, _, _ in members],
        curves.pop("det_return_mean"),
        curves.pop("stoch_return_mean"),
        expert,
        curves,
        tuple(setting_tags(first_config)),
        left_out,
        evaluated,
    )


def _number(text: str | None) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def first_reach(curve: np.ndarray, level: float) -> float:
    """First iteration (metrics.csv rows are iterations 1, 2, ...) with curve >= level; NaN
    when never reached."""
    return float(first_at_or_above(curve, level, start=1))


def fmt_iters(value: float, last: int) -> str:
    """A first iteration as the tables show it: the number, or "> last" for never (NaN)."""
    return f"> {last}" if np.isnan(value) else str(int(value))


def ahead_of(first: float, last: int, other: float, other_last: int) -> bool | None:
    """Whether ``first`` (NaN: not within ``last`` iterations) is certainly fewer iterations
    than ``other`` (NaN: not within ``other_last``): True when fewer, False when more, None when
    the two cannot be told apart (equal, or one never reached and the other not known to
    come before or after it)."""
    if not np.isnan(first) and not np.isnan(other):
        return None if first == other else bool(first < other)
    if not np.isnan(first):  # other > other_last
        return True if first <= other_last else None
    if not np.isnan(other):
        behind = ahead_of(other, other_last, first, last)
        return None if behind is None else not behind
    return None


def level_firsts(group: Group) -> dict[float, tuple[float, int]]:
    """At each of ``LEVELS``: the first iteration at which the group's mean curve over seeds
    reaches that share of the expert (NaN: never), and the iterations run."""
    last = group.det.shape[1]
    return {level: (first_reach(group.det.mean(0), level * group.expert), last) for level in LEVELS}


def baseline_of(g: Group, groups: list[Group]) -> Group | None:
    """The group of the same env, objective and setting without bootstrapping (MaxEntIRL or
    f-IRL alone), the reference of speed-ups and probabilities of improvement."""
    # SQIL is measured against MaxEntIRL, the IRL loop it does without.
    objective = "maxentirl" if g.bootstrap == "sqil" else g.method.split("/")[0]
    return next(
        (
            b
            for b in groups
            if b.env == g.env
            and b.bootstrap == BASELINE
            and b.method.split("/")[0] == objective
            and b.setting == g.setting
        ),
        None,
    )


def task_of(env: str) -> str:
    """The paper's task name of a gymnasium env id ("Hopper-v5" -> "Hopper")."""
    return env.split("-v")[0]


def paper_first(env: str, bootstrap: str, level_index: int) -> tuple[float, int] | None:
    """The paper's iterations for ``env``'s task, a bootstrap (MaxEntIRL alone, with ERB, with
    ERB+EQB) and one of ``LEVELS``, as ours are: (first, iterations run), first NaN where the
    paper says "> N". None where the paper has no such cell."""
    task = task_of(env)
    row = PAPER_ITERATIONS.get(task, {}).get(bootstrap)
    if row is None:
        return None
    first = float(row[level_index])
    # The paper gives its iterations run only beside a "> N"; elsewhere they are at least the
    # first iteration at the level, all that ordering and speed-ups need of them.
    run = PAPER_RUN.get((task, bootstrap))
    return first, run if run is not None else int(first)


def paper_cell(group: Group, level_index: int) -> tuple[float, int] | None:
    """``paper_first`` of this group's task, method and level; None where the paper has no
    table for it (f-IRL, a variant of EQB, a task it did not run)."""
    objective, _, rest = group.method.partition("/")
    if objective != "maxentirl" or rest != group.bootstrap:  # variants carry "[...]"
        return None
    return paper_first(group.env, group.bootstrap, level_index)


def paper_iterations(env: str) -> dict[str, dict[float, tuple[float, int]]]:
    """The paper's (first, iterations run) at each of ``LEVELS`` on ``env``'s task, by
    bootstrap ("none", "erb", "erb+eqb"); empty for a task the paper did not run."""
    return {
        bootstrap: {level: paper_first(env, bootstrap, k) for k, level in enumerate(LEVELS)}
        for bootstrap in PAPER_ITERATIONS.get(task_of(env), {})
    }
