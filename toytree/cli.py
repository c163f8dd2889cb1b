"""``python -m toytree figures | claims | run``: the toy experiments from the command line.

Every ToyConfig field is also an option (``--field-name``), so the dataclass is the one
source of truth. Bad input ends with one line on stderr and exit code 2, never a traceback;
outputs are staged in a temporary folder and moved into place only when everything succeeded.
"""

from __future__ import annotations

import argparse
import ast
import functools
import inspect
import os
import re
import sys
import tempfile
import types
import typing
from dataclasses import MISSING, fields

import numpy as np

from toytree.config import METHODS, ToyConfig
from toytree.runs import TrainingDiverged

SMOKE = {"iterations": 20, "sac_updates": 2, "rollouts": 4, "eval_episodes": 16, "seeds": 2}
FIGURES = ("tree_mdp.png", "shaky_hands.png", "curves.csv")


class UsageError(Exception):
    """Bad input: reported as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> typing.NoReturn:
        raise UsageError(message)


@functools.cache
def field_help() -> dict[str, str]:
    """The first sentence of each ToyConfig field's docstring, read from the source."""
    tree = ast.parse(inspect.getsource(ToyConfig))
    body = tree.body[0].body
    found = {}
    for field_node, doc in zip(body, body[1:], strict=False):
        if isinstance(field_node, ast.AnnAssign) and isinstance(doc, ast.Expr):
            text = re.sub(r"^Open\.\s*", "(open) ", " ".join(str(doc.value.value).split()))
            found[field_node.target.id] = re.split(r"(?<!Eq)\.\s+(?=[A-Z(`])", text)[0]
    return found


def add_config_options(parser: argparse.ArgumentParser) -> None:
    """One option per ToyConfig field; only the options given end up in the namespace."""
    group = parser.add_argument_group("ToyConfig fields (documented in toytree/config.py)")
    for f in fields(ToyConfig):
        flag = "--" + f.name.replace("_", "-")
        hint = typing.get_type_hints(ToyConfig)[f.name]
        default = f.default if f.default is not MISSING else None
        help_text = f"{field_help().get(f.name, '')} (default {default})".replace("%", "%%")
        if hint is bool:
            group.add_argument(
                flag,
                dest=f.name,
                action=argparse.BooleanOptionalAction,
                default=argparse.SUPPRESS,
                help=help_text,
            )
        elif typing.get_origin(hint) is tuple:
            element = typing.get_args(hint)[0]
            group.add_argument(
                flag,
                dest=f.name,
                type=element,
                nargs="+",
                default=argparse.SUPPRESS,
                help=help_text,
            )
        else:
            if isinstance(hint, types.UnionType):  # int | None
                hint = next(a for a in typing.get_args(hint) if a is not type(None))
            group.add_argument(
                flag, dest=f.name, type=hint, default=argparse.SUPPRESS, help=help_text
            )


def build_parser() -> Parser:
    parser = Parser(prog="python -m toytree", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    figures = commands.add_parser("figures", help="run the tree grid and shaky hands; plot")
    figures.add_argument("--out", default="results/toytree", help="output folder")
    figures.add_argument("--smoke", action="store_true", help="tiny settings, a few seconds")
    figures.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    add_config_options(figures)

    claims = commands.add_parser("claims", help="check the paper's toy claims on curves.csv")
    claims.add_argument(
        "--from",
        dest="source",
        default="results/toytree",
        help="folder holding curves.csv (claims.txt is written there too)",
    )
    claims.add_argument(
        "--sensitivity",
        action="store_true",
        help="rerun the claims under the alternative settings (minutes)",
    )
    claims.add_argument("--smoke", action="store_true", help="tiny settings for --sensitivity")
    claims.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    add_config_options(claims)

    study = commands.add_parser("eqb-study", help="EQB's ablations on the tree (minutes)")
    study.add_argument("--out", default="results/toytree", help="folder for eqb_study.txt")
    study.add_argument("--smoke", action="store_true", help="tiny settings, a few seconds")
    add_config_options(study)

    run = commands.add_parser("run", help="one configuration, several seeds")
    run.add_argument("--method", default="erb+eqb", help=f"one of {', '.join(METHODS)}")
    run.add_argument("--out", default=None, help="folder for curves.csv (optional)")
    run.add_argument("--smoke", action="store_true", help="tiny settings")
    add_config_options(run)
    return parser


def make_config(args: argparse.Namespace) -> ToyConfig:
    given = {f.name: getattr(args, f.name) for f in fields(ToyConfig) if hasattr(args, f.name)}
    for name, value in given.items():
        if isinstance(value, list):
            given[name] = tuple(value)
    base = SMOKE if getattr(args, "smoke", False) else {}
    return ToyConfig(**{**base, **given})


def writable_folder(path: str) -> str:
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path):
            pass
    except OSError as error:
        raise UsageError(f"cannot write to output folder {path!r}: {error.strerror}") from None
    return path


def publish(stage: str, out: str, names: tuple[str, ...]) -> None:
    """Move finished files from the staging folder into ``out`` (each move is atomic)."""
    for name in names:
        os.replace(os.path.join(stage, name), os.path.join(out, name))


def command_figures(args: argparse.Namespace) -> None:
    from toytree.experiments import run_experiments, write_curves
    from toytree.plots import shaky_figure, tree_figure

    config = make_config(args)
    out = writable_folder(args.out)
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    curves = run_experiments(config, range(config.seeds), args.workers)
    with tempfile.TemporaryDirectory(dir=out, prefix=".staging-") as stage:
        write_curves(curves, os.path.join(stage, "curves.csv"))
        expert = float(config.depth)
        tree_figure(
            curves,
            config.grid_branchings,
            config.grid_policy_lrs,
            expert,
            os.path.join(stage, "tree_mdp.png"),
        )
        shaky_figure(
            curves,
            config.shaky_probability,
            config.shaky_policy_lr,
            expert,
            os.path.join(stage, "shaky_hands.png"),
        )
        publish(stage, out, FIGURES)
    print(f"wrote {', '.join(os.path.join(out, n) for n in FIGURES)}")


def command_claims(args: argparse.Namespace) -> None:
    from toytree.claims import claims_report
    from toytree.experiments import read_curves

    source = args.source
    curves = read_curves(os.path.join(source, "curves.csv"))
    report = claims_report(curves, os.path.join(source, "curves.csv"))
    print(report)
    save_text(source, "claims.txt", report)
    if args.sensitivity:
        from toytree.sensitivity import sensitivity_table

        config = make_config(args)
        table = sensitivity_table(
            config, range(config.seeds), args.workers, lambda m: print(m, file=sys.stderr)
        )
        print("\nclaims under alternative settings\n" + table)
        save_text(source, "sensitivity.txt", table)


def save_text(folder: str, name: str, text: str) -> None:
    try:
        with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".tmp") as f:
            f.write(text + "\n")
        os.chmod(f.name, 0o644)
        os.replace(f.name, os.path.join(folder, name))
    except OSError as error:
        print(
            f"toytree: warning: could not save {name} in {folder}: {error.strerror}",
            file=sys.stderr,
        )


def command_eqb_study(args: argparse.Namespace) -> None:
    from toytree.eqb_study import eqb_study

    out = writable_folder(args.out)
    table, _ = eqb_study(make_config(args), lambda m: print(m, file=sys.stderr))
    print(table)
    save_text(out, "eqb_study.txt", table)


def command_run(args: argparse.Namespace) -> None:
    from toytree.claims import auc, show_t90, t90
    from toytree.experiments import Job, collect_curves, write_curves
    from toytree.runs import train_lanes

    config = make_config(args)
    if args.method not in METHODS:
        raise UsageError(f"unknown method {args.method!r}; choose from {', '.join(METHODS)}")
    out = writable_folder(args.out) if args.out else None
    seeds = tuple(range(config.seeds))
    with np.errstate(all="ignore"):
        returns, errors, _ = train_lanes(config, args.method, seeds)
    expert = float(config.depth)
    print(
        f"{args.method} on b={config.branching}, depth {config.depth}, shaky {config.shaky:g}"
        f"{', parent action' if config.parent_action else ''}, eta_pi {config.policy_lr:g}; "
        f"{config.iterations} iterations, expert return {expert:g}"
    )
    for seed, curve, se in zip(seeds, returns, errors[:, -1], strict=True):
        se_text = f" (MC s.e. {se:.3f})" if se > 0 else ""
        print(
            f"  seed {seed}: final return {curve[-1]:.3f}{se_text}, "
            f"T90 {show_t90(t90(curve[None], expert), config.iterations)}, "
            f"AUC {auc(curve[None], expert)[0]:.3f}"
        )
    if out is not None:
        job = Job("run", config, (args.method,), (config.policy_lr,), seeds)
        with tempfile.TemporaryDirectory(dir=out, prefix=".staging-") as stage:
            write_curves(collect_curves([job], [returns]), os.path.join(stage, "curves.csv"))
            publish(stage, out, ("curves.csv",))
        print(f"wrote {os.path.join(out, 'curves.csv')}")


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        commands = {"figures": command_figures, "claims": command_claims,
                    "eqb-study": command_eqb_study, "run": command_run}
        commands[args.command](args)
    except (UsageError, ValueError, TrainingDiverged) as error:
        print(f"toytree: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("toytree: interrupted", file=sys.stderr)
        return 130
    except SystemExit as done:  # --help and --version print and exit 0 through argparse
        return int(done.code or 0)
    except Exception as error:  # a bug: still one line, but say so
        print(f"toytree: internal error: {type(error).__name__}: {error}", file=sys.stderr)
        return 1
    return 0
