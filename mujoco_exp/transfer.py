"""``transfer``: does a learned reward train a fresh agent? Reward transfer, and its reader.

What inverse RL is for is the reward. ``transfer`` trains a fresh SAC, with f-IRL's settings and
nothing of imitation (no demos, no ERB, no EQB), on a frozen reward: a snapshot of an IRL run's
r(s) (``mujoco_exp.snapshots``) or ``true``, the task's own reward (the control). Every
``eval_every`` steps it evaluates the true deterministic and stochastic return. A reward that
pays for what the expert does trains an agent towards the expert's return; one that has not yet
learned it does not, however fast the IRL run's own policy was.

The run folder is ``train-expert``'s (resumable, exact), plus ``reward.pt``, a copy of the
snapshot it trains on: a resume with another snapshot at the same path is refused.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mujoco_exp.config import TRUE_REWARD, TransferConfig
from mujoco_exp.csvrows import complete_rows
from mujoco_exp.results import expert_return, method_name
from mujoco_exp.run_folder import RunDir, atomic_write_bytes
from toytree.errors import UserError


def run_transfer(config: TransferConfig) -> RunDir:
    """Train (or resume) one transfer run until ``config.steps``."""
    from mujoco_exp.expert import train_expert
    from mujoco_exp.snapshots import load_snapshot

    reward, snapshot = None, None
    if config.reward != TRUE_REWARD:
        reward, _ = load_snapshot(config.reward, env=config.env)
        snapshot = Path(config.reward).read_bytes()
    run = RunDir(config.out, config, kind="transfer", mutable=TransferConfig.MUTABLE)
    kept = run.path / "reward.pt"
    if snapshot is not None:
        if kept.exists() and kept.read_bytes() != snapshot:
            raise UserError(
                f"{run.path} was trained on another reward than {config.reward} "
                "(the file changed since); use another --out"
            )
        if not kept.exists():
            atomic_write_bytes(kept, snapshot)
    return train_expert(config, reward=reward, kind="transfer")


@dataclass
class TransferResult:
    """One transfer run as the tables read it."""

    env: str
    method: str | None  # the IRL run's method (``results.method_name``); None: the true reward
    source_seed: int | None  # the IRL run's seed
    source_iteration: int | None  # reward updates behind the snapshot
    seed: int  # the fresh SAC's seed
    steps: int  # environment steps of the last evaluation
    final: float  # deterministic return of the last evaluation
    last5: float  # mean deterministic return of the last 5 evaluations
    finished: bool

    @property
    def source(self) -> str:
        """``METHOD sS @ I`` (the IRL run and the snapshot's iteration), or ``true reward``."""
        if self.method is None:
            return "true reward"
        return f"{self.method} s{self.source_seed} @ {self.source_iteration}"


def transfer_result(run: Path, config: dict) -> TransferResult | None:
    """A transfer run folder read (None before its first evaluation)."""
    from mujoco_exp.snapshots import load_snapshot

    rows = complete_rows(run / "metrics.csv")
    if not rows:
        return None
    method = source_seed = source_iteration = None
    if (run / "reward.pt").exists():
        _, meta = load_snapshot(run / "reward.pt")
        # Snapshots of the first runs with them (Hopper seeds 3 and 4) lack the run's config;
        # those runs used the defaults but for these fields.
        named = meta.get("config") or {
            "reward_net": meta["structure"],
            "expert_fraction": 0.5,
            **meta,
        }
        method, source_seed, source_iteration = method_name(named), meta["seed"], meta["iteration"]
    det = [float(r["det_return_mean"]) for r in rows]
    steps = int(rows[-1]["step"])
    return TransferResult(
        config["env"],
        method,
        source_seed,
        source_iteration,
        int(config["seed"]),
        steps,
        det[-1],
        float(np.mean(det[-5:])),
        steps >= config["steps"],
    )


def transfer_results(root: str | Path) -> list[TransferResult]:
    """Every transfer run under ``root``, the true-reward control first, then by source."""
    found = []
    for config_file in sorted(Path(root).rglob("config.json")):
        try:
            config = json.loads(config_file.read_text())
        except ValueError:
            continue
        if isinstance(config, dict) and config.get("kind") == "transfer":
            result = transfer_result(config_file.parent, config)
            if result is not None:
                found.append(result)
    return sorted(found, key=lambda r: (r.method is not None, r.source, r.seed))


def transfer_table(results: list[TransferResult], expert_return: float) -> list[str]:
    """Markdown rows: each transfer run's true return at its budget, as a share of the expert,
    the true-reward control first."""
    lines = [
        "| reward trained on | SAC seed | steps | return at the budget (% of expert) "
        "| mean of the last 5 evaluations (% of expert) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in results:
        note = "" if r.finished else " (still going)"
        lines.append(
            f"| {r.source}{note} | {r.seed} | {r.steps} | {r.final:.0f} "
            f"({r.final / expert_return:.0%}) | {r.last5:.0f} ({r.last5 / expert_return:.0%}) |"
        )
    return lines


def shipped_expert_return(env: str) -> float:
    """The demonstrations' average return of the env's shipped expert (``experts/ENV``), the
    level that transfer shares are shares of, as for the IRL tables."""
    value = expert_return(Path(__file__).resolve().parents[1] / "experts" / env / "demos.json")
    if value is None:
        raise UserError(f"no shipped expert for {env}: give --expert-return")
    return value


def transfer_report(paths: list[str], out: str, expert_override: float | None) -> str | None:
    """The transfer table of every transfer run under ``paths`` (None if there is none),
    also written to ``out``/transfer.md."""
    results = [r for path in paths for r in transfer_results(path)]
    if not results:
        return None
    envs = {r.env for r in results}
    if len(envs) > 1:
        raise UserError(f"transfer runs of several envs ({', '.join(sorted(envs))}): one at a time")
    (env,) = envs
    expert = expert_override or shipped_expert_return(env)
    lines = [
        f"Reward transfer on {env}: a fresh SAC on each frozen reward, true deterministic "
        f"return (shares of the demonstrations' {expert:.1f})",
        "",
        *transfer_table(results, expert),
    ]
    text = "\n".join(lines)
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out_dir / "transfer.md", (text + "\n").encode())
    return text


def transfer_cell(method: str, env: str, results: list[TransferResult], expert: float) -> str:
    """The headline's transfer cell of one method: per snapshot iteration, the mean share of
    the expert that fresh SACs reach on its rewards, each IRL seed's in brackets (finished
    transfer runs only)."""
    mine = [r for r in results if r.finished and r.method == method and r.env == env]
    parts = []
    for iteration in sorted({r.source_iteration for r in mine}):
        shares = [
            (r.source_seed, r.final / expert) for r in mine if r.source_iteration == iteration
        ]
        seeds = ", ".join(f"s{s} {v:.0%}" for s, v in shares)
        parts.append(f"@{iteration}: {np.mean([v for _, v in shares]):.0%} ({seeds})")
    return "; ".join(parts) or "-"


def control_line(env: str, results: list[TransferResult], expert: float) -> str | None:
    """The true-reward control under the headline, or None without one."""
    control = [r for r in results if r.finished and r.method is None and r.env == env]
    if not control:
        return None
    returns = ", ".join(f"{r.final:.0f} ({r.final / expert:.0%}, seed {r.seed})" for r in control)
    steps = control[0].steps
    return f"- {env}, transfer control (a fresh SAC on the true reward, {steps} steps): {returns}"
