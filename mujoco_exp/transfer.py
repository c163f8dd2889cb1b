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

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mujoco_exp.config import TRUE_REWARD, TransferConfig
from mujoco_exp.runs import RunDir, atomic_write_bytes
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

    source: str  # the IRL run's method and seed, and the snapshot's iteration, or "true reward"
    seed: int
    steps: int  # environment steps of the last evaluation
    final: float  # deterministic return of the last evaluation
    last5: float  # mean deterministic return of the last 5 evaluations
    finished: bool


def transfer_source(path: Path) -> str:
    """A transfer run's reward, named from its copy of the snapshot: ``METHOD sS @ iteration I``,
    or ``true reward``."""
    from mujoco_exp.report import method_name
    from mujoco_exp.snapshots import load_snapshot

    kept = path / "reward.pt"
    if not kept.exists():
        return "true reward"
    _, meta = load_snapshot(kept)
    config = {"reward_net": meta["structure"], "expert_fraction": 0.5, **meta}
    return f"{method_name(config)} s{meta['seed']} @ {meta['iteration']}"


def transfer_results(root: str | Path) -> list[TransferResult]:
    """Every transfer run under ``root``, ordered by source and seed."""
    found = []
    for config_file in sorted(Path(root).rglob("config.json")):
        try:
            config = json.loads(config_file.read_text())
        except ValueError:
            continue
        if not isinstance(config, dict) or config.get("kind") != "transfer":
            continue
        metrics = config_file.parent / "metrics.csv"
        if not metrics.exists():
            continue
        with open(metrics, newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            continue
        det = [float(r["det_return_mean"]) for r in rows]
        steps = int(rows[-1]["step"])
        found.append(
            TransferResult(
                transfer_source(config_file.parent),
                int(config["seed"]),
                steps,
                det[-1],
                float(np.mean(det[-5:])),
                steps >= config["steps"],
            )
        )
    return sorted(found, key=lambda r: (r.source != "true reward", r.source, r.seed))


def transfer_table(results: list[TransferResult], expert_return: float) -> list[str]:
    """Markdown rows: each transfer run's true return at its budget, as a share of the expert,
    the true-reward control first."""
    lines = [
        "| reward trained on | SAC seed | steps | return at the budget | share of the expert "
        "| mean of the last 5 evaluations |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in results:
        note = "" if r.finished else " (still going)"
        share = r.final / expert_return if math.isfinite(expert_return) else float("nan")
        lines.append(
            f"| {r.source}{note} | {r.seed} | {r.steps} | {r.final:.0f} | {share:.0%} | "
            f"{r.last5:.0f} ({r.last5 / expert_return:.0%}) |"
        )
    return lines
