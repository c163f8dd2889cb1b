"""``report RUN_DIR...``: curves and the iterations to 50, 70 and 90% (the paper's Tables 3, 1, 4).

Runs are grouped by env and method (objective, bootstrap and, for ERB, the expert fraction).
The expert level is the demonstrations' average return, as in the paper, whose levels are
shares of its "Average Demonstration Performance" (Table 2); the expert's return in a fresh
deterministic evaluation is shown beside it. For a group, the iterations to reach a level L
(50, 70, 90% of that return) is the first iteration at which the *mean over seeds* of the
deterministic return reaches L (the paper's curves are seed means;
``toytree.levels.first_at_or_above``, NaN for never); a group that never reaches L is shown
as "> its last iteration". Its spread: each seed's own first iteration at L, and, with at
least ``MIN_SEEDS_FOR_CI`` seeds, a 95% bootstrap interval over resampled seeds.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mujoco_exp.csvrows import complete_rows
from mujoco_exp.demos import EVALUATED_RETURN, expert_return
from mujoco_exp.figures import plot, plot_diagnostics
from mujoco_exp.run_folder import STOPPED_FILE
from toytree import paper, stats
from toytree.errors import UserError
from toytree.levels import first_at_or_above

LEVELS = (0.5, 0.7, 0.9)
FINAL_WINDOW = 5  # iterations averaged for the "where does it end" table
MIN_SEEDS_FOR_CI = 2
BUDGETS = (10, 20, 40, 60, 100, 200)  # iteration budgets of the interval-estimate tables
BASELINE = "none"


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


RUN_KEYS = ("env", "seed", "objective", "bootstrap")  # what every IRL config.json holds


def warn(message: str) -> None:
    """One warning line on stderr: a malformed folder is skipped, the report goes on."""
    print(f"mujoco_exp: warning: {message}", file=sys.stderr)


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


def still_going(run: Path, config: dict, rows: int) -> bool:
    """A run with fewer ``rows`` than its configured iterations and no guard stop
    (``stopped.json``): one that a later session resumes from its committed checkpoint."""
    return rows < config.get("iterations", 0) and not (run / STOPPED_FILE).exists()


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
    found: dict[tuple[str, str], list[tuple[int, dict, list[dict]]]] = {}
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
    groups = []
    order = {"none": 0, "erb": 1, "erb+eqb": 2}
    for (env, method), members in sorted(
        found.items(),
        key=lambda kv: (
            kv[0][0],
            kv[0][1].split("/")[0],
            order[kv[1][0][1]["bootstrap"]],
            kv[0][1],
        ),
    ):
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
        groups.append(
            Group(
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
        )
    return groups


def _number(text: str | None) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def first_reach(curve: np.ndarray, level: float) -> float:
    """First iteration (metrics.csv rows are iterations 1, 2, ...) with curve >= level; NaN
    when never reached."""
    return float(first_at_or_above(curve, level, start=1))


def crossing_interval(det: np.ndarray, level: float) -> tuple[float, float]:
    """95% bootstrap interval over resampled seeds of the first iteration at which the mean
    curve reaches ``level`` (a resample that never reaches it counts as last iteration + 1)."""
    last = det.shape[1]

    def crossing(idx: np.ndarray) -> float:
        first = first_reach(det[idx].mean(0), level)
        return last + 1.0 if np.isnan(first) else first

    return stats.seed_interval(len(det), crossing)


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


def fmt_iters(value: float, last: int) -> str:
    return f"> {last}" if np.isnan(value) else str(int(value))


def speedup(base: float, base_last: int, ours: float, our_last: int) -> str:
    if np.isnan(ours):
        return "n/a" if np.isnan(base) else f"< {base / our_last:.2f}x"
    if np.isnan(base):
        return f"> {base_last / ours:.2f}x"
    return f"{base / ours:.2f}x"


def paired_speedup(g: Group, base: Group, level: float) -> str:
    """The speed-up of ``g`` over ``base`` at ``level`` (a return), on the seeds both hold:
    ``speedup`` of the iterations their seed means first reach it. Where the seed sets
    differ the cell names the shared ones, since a mean over other seeds is another
    experiment (a seed that happens to be slow would count on one side only)."""
    shared = sorted(set(g.seeds) & set(base.seeds))
    if not shared:
        return "n/a (no shared seed)"

    def mean_curve(group: Group) -> np.ndarray:
        return group.det[[group.seeds.index(s) for s in shared]].mean(0)

    cell = speedup(
        first_reach(mean_curve(base), level),
        base.det.shape[1],
        first_reach(mean_curve(g), level),
        g.det.shape[1],
    )
    if shared == sorted(g.seeds) == sorted(base.seeds):
        return cell
    return f"{cell} on seed{'s' * (len(shared) > 1)} {', '.join(map(str, shared))}"


def table(groups: list[Group], level: float) -> list[str]:
    """Markdown table rows for one level: iterations, spread and speed-up over ``none``."""
    lines = [
        f"### Iterations to {level:.0%} of the demonstrations' return "
        f"(the paper's Table {paper.level_table(level)})",
        "",
        "| env | method | seeds | iterations | per seed | 95% CI | speed-up vs none |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        last = g.det.shape[1]
        ours = first_reach(g.det.mean(0), level * g.expert)
        base = baseline_of(g, groups)
        per_seed = ", ".join(fmt_iters(first_reach(c, level * g.expert), last) for c in g.det)
        ci = "-"
        if len(g.seeds) >= MIN_SEEDS_FOR_CI:
            lo, hi = crossing_interval(g.det, level * g.expert)
            ci = f"[{lo:.0f}, {hi:.0f}]" + (" (censored)" if hi > last else "")
        up = "-"
        if base is not None and base is not g:
            up = paired_speedup(g, base, level * g.expert)
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {fmt_iters(ours, last)} | "
            f"{per_seed} | {ci} | {up} |"
        )
    return lines


def final_table(groups: list[Group], window: int = FINAL_WINDOW) -> list[str]:
    """Markdown rows: the deterministic return averaged over each seed's last ``window``
    iterations, as a share of the expert's; a method that reaches a level and falls back shows
    here, where the iterations-to-level tables cannot see it."""
    lines = [
        f"### Deterministic return over the last {window} iterations",
        "",
        "| env | method | seeds | iterations | mean (% of the demonstrations' return) | per seed |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        per_seed = g.det[:, -window:].mean(1)
        seeds = ", ".join(f"{v:.0f}" for v in per_seed)
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {g.det.shape[1]} | "
            f"{per_seed.mean():.0f} ({per_seed.mean() / g.expert:.0%}) | {seeds} |"
        )
    return lines


def normalised_scores(g: Group, budget: int) -> np.ndarray:
    """Per seed: the deterministic return over iterations ``budget - FINAL_WINDOW + 1`` to
    ``budget``, as a share of the demonstrations' return (a window, so one lucky evaluation
    does not decide)."""
    return g.det[:, max(budget - FINAL_WINDOW, 0) : budget].mean(1) / g.expert


def interval_table(groups: list[Group]) -> list[str]:
    """Markdown rows: the IQM of the normalised return (a share of the demonstrations') at
    each budget the runs reach, with its 95% bootstrap interval over seeds, and the probability
    that a seed of the method beats a seed of MaxEntIRL alone (``none``) at that budget, with
    its interval (the two methods' seeds resampled separately)."""
    lines = [
        "### Interval estimates: return as a share of the demonstrations' (mean of the "
        f"{FINAL_WINDOW} iterations up to each budget), IQM over seeds [95% CI]; "
        "P(improvement) over none",
        "",
        "| env | method | seeds | budget | IQM [95% CI] | P(improvement over none) [95% CI] |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        base = baseline_of(g, groups)
        for budget in (b for b in BUDGETS if b <= g.det.shape[1]):
            x = normalised_scores(g, budget)
            value = stats.show(stats.iqm(x), *stats.interval((x,), stats.iqm))
            p = "-"
            if base is not None and base is not g and budget <= base.det.shape[1]:
                y = normalised_scores(base, budget)
                p = stats.show(
                    stats.probability_of_improvement(x, y),
                    *stats.interval((x, y), stats.probability_of_improvement),
                )
            lines.append(f"| {g.env} | {g.method} | {len(g.seeds)} | {budget} | {value} | {p} |")
    return lines


def stays_fraction(curve: np.ndarray, level: float) -> float:
    """Share of the iterations from the first one at ``level`` (inclusive) to the last that are
    at ``level`` or above: 1 for a method that stays, NaN for one that never gets there."""
    first = first_reach(curve, level)
    return float("nan") if np.isnan(first) else float(np.mean(curve[int(first) - 1 :] >= level))


def loss_slope(loss: np.ndarray) -> float:
    """Least-squares slope of the critic loss per iteration (NaN with fewer than 2 points)."""
    ok = np.isfinite(loss)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.flatnonzero(ok) + 1.0, loss[ok], 1)[0])


def stability_table(groups: list[Group], level: float = 0.9) -> list[str]:
    """Markdown rows: how a method stays once it gets to ``level``, and how its critic loss
    moves (the EQB stability study's measures), per seed."""
    lines = [
        f"### Staying at {level:.0%} of the demonstrations' return, and the critic loss",
        "",
        "| env | method | seeds | iterations | first at level | share of later iterations "
        "at level | critic-loss slope per iteration | critic loss, last iteration |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for g in groups:
        last = g.det.shape[1]
        loss = g.metrics.get("loss_q", np.full_like(g.det, np.nan))
        first = ", ".join(fmt_iters(first_reach(c, level * g.expert), last) for c in g.det)
        stays = ", ".join(
            "-" if np.isnan(v) else f"{v:.0%}"
            for v in (stays_fraction(c, level * g.expert) for c in g.det)
        )
        slopes = ", ".join(f"{round(loss_slope(seed_loss), 3) + 0.0:+.3f}" for seed_loss in loss)
        finals = ", ".join(f"{v:.3g}" for v in loss[:, -1])
        lines.append(
            f"| {g.env} | {g.method} | {len(g.seeds)} | {last} | {first} | {stays} | "
            f"{slopes} | {finals} |"
        )
    return lines


def report(
    paths: list[str], out: str, expert_override: float | None = None, iterations: int | None = None
) -> str:
    """The report's text; report.md and the figures are written to ``out`` (see
    ``write_report``). Refused, with nothing written, when no run has finished an iteration."""
    groups = load_groups(paths, expert_override, iterations)
    out_dir = Path(out)
    if not groups:
        raise UserError(
            f"no run under {' '.join(paths)} has finished an iteration: no report to write "
            f"(what {out_dir} holds is left as it is)"
        )
    lines = [
        "Expert returns: the demonstrations' average return, which every level and share "
        f"below is a share of (the paper's Table {paper.EXPERT_TABLE}), and the expert's "
        "fresh deterministic evaluation:",
        "",
        "| env | demonstrations | fresh deterministic evaluation |",
        "| --- | --- | --- |",
        *sorted({f"| {g.env} | {g.expert:.1f} | {g.expert_evaluated:.1f} |" for g in groups}),
        "",
    ]
    for level in LEVELS:
        lines += table(groups, level) + [""]
    lines += final_table(groups) + [""]
    lines += interval_table(groups) + [""]
    lines += stability_table(groups) + [""]
    left_out = [run for g in groups for run in g.left_out]
    if left_out:
        lines += ["Left out (their groups hold finished runs):", *(f"- {r}" for r in left_out), ""]
    text = "\n".join(lines)
    for path in write_report(out_dir, text, groups):
        text += f"\nfigure: {path}"
    return text


def write_report(out_dir: Path, text: str, groups: list[Group]) -> list[Path]:
    """report.md and the figures, drawn into a temporary folder inside ``out_dir`` and then
    renamed over the old ones: a failed write (a full disk) leaves the old report whole and
    no temporary file behind. Returns the figures' paths."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=out_dir, prefix=".report-"))
    except OSError as e:
        raise UserError(f"cannot write the report to {out_dir}: {e.strerror or e}") from None
    try:
        (staging / "report.md").write_text(text)
        figures = plot(groups, staging) + plot_diagnostics(groups, staging)
        for path in [staging / "report.md", *figures]:
            os.replace(path, out_dir / path.name)
    except OSError as e:
        raise UserError(
            f"cannot write the report to {out_dir}: {e.strerror or e}; the old report is kept"
        ) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out_dir / path.name for path in figures]
