"""Command line: ``python -m mujoco_exp train-expert|demos|irl|sweep|report ...``.

Every bad input ends with one line on stderr and exit code 2 (no traceback).
"""

from __future__ import annotations

import argparse
import sys

from mujoco_exp.config import (
    DemosConfig,
    ExpertConfig,
    IRLConfig,
    add_arguments,
    from_arguments,
    validate,
)
from mujoco_exp.runs import UserError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line instead of argparse's usage block
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _train_expert(args: argparse.Namespace) -> None:
    from mujoco_exp.expert import train_expert

    config = from_arguments(args, ExpertConfig)
    validate(config)
    run = train_expert(config)
    print(f"expert run in {run.path}")


def _demos(args: argparse.Namespace) -> None:
    from mujoco_exp.demos import record_demos

    config = from_arguments(args, DemosConfig)
    validate(config)
    meta = record_demos(config)
    print(f"{meta['transitions']} transitions in {config.out}; expert deterministic return "
          f"{meta['expert_det_return_mean']:.1f} +- {meta['expert_det_return_std']:.1f}, "
          f"stochastic {meta['expert_stoch_return_mean']:.1f} +- "
          f"{meta['expert_stoch_return_std']:.1f} ({meta['eval_episodes']} episodes each)")


def _irl(args: argparse.Namespace) -> None:
    from mujoco_exp.irl import run_irl

    config = from_arguments(args, IRLConfig)
    validate(config)
    run = run_irl(config)
    print(f"irl run in {run.path}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m mujoco_exp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("train-expert", help="train SAC on the true reward (resumable)")
    add_arguments(p, ExpertConfig)
    p.set_defaults(func=_train_expert)
    p = sub.add_parser("demos", help="roll a trained expert out into a demonstration file")
    add_arguments(p, DemosConfig)
    p.set_defaults(func=_demos)
    p = sub.add_parser("irl", help="MaxEntIRL / f-IRL with ERB and EQB (resumable)")
    add_arguments(p, IRLConfig)
    p.set_defaults(func=_irl)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (UserError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted; the last checkpoint is kept", file=sys.stderr)
        return 130
    return 0
