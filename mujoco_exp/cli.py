"""Command line: ``python -m mujoco_exp train-expert|demos|irl|sweep|report ...``.

Every bad input ends with one line on stderr and exit code 2 (no traceback).
"""

from __future__ import annotations

import argparse
import sys

from mujoco_exp.config import ExpertConfig, add_arguments, from_arguments, validate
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


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m mujoco_exp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("train-expert", help="train SAC on the true reward (resumable)")
    add_arguments(p, ExpertConfig)
    p.set_defaults(func=_train_expert)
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
