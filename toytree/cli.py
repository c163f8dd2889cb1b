"""``python -m toytree figures | claims | eqb-study | run``: the toy experiments.

Every ToyConfig field is also an option (``--field-name``, built by ``toytree.configcli``), so
the dataclass is the one source of truth. Bad input ends with one line on stderr and exit code
2 (``toytree.configcli.run_cli``); a bug shows its traceback. Outputs are staged in a temporary
folder and moved into place only when everything succeeded.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile

import numpy as np

from toytree.config import METHODS, ToyConfig, check_method
from toytree.configcli import Parser, config_from_args, run_command
from toytree.configcli import add_config_options as add_dataclass_options
from toytree.errors import UserError

SMOKE = {"iterations": 20, "sac_updates": 2, "rollouts": 4, "eval_episodes": 16, "seeds": 2}
FIGURES = ("tree_mdp.png", "shaky_hands.png", "curves.csv")


def add_config_options(parser: argparse.ArgumentParser) -> None:
    """One option per ToyConfig field; only the options given end up in the namespace."""
    add_dataclass_options(
        parser, ToyConfig, title="ToyConfig fields (documented in toytree/config.py)"
    )


def build_parser() -> Parser:
    parser = Parser(prog="python -m toytree", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    figures = commands.add_parser("figures", help="run the tree grid and shaky hands; plot")
    figures.add_argument("--out", default="results/toytree", help="output folder")
    figures.add_argument("--smoke", action="store_true", help="tiny settings, a few seconds")
    figures.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    add_config_options(figures)
    figures.set_defaults(func=command_figures)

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
    claims.set_defaults(func=command_claims)

    study = commands.add_parser("eqb-study", help="EQB's ablations on the tree (minutes)")
    study.add_argument("--out", default="results/toytree", help="folder for eqb_study.txt")
    study.add_argument("--smoke", action="store_true", help="tiny settings, a few seconds")
    add_config_options(study)
    study.set_defaults(func=command_eqb_study)

    run = commands.add_parser("run", help="one configuration, several seeds")
    run.add_argument("--method", default="erb+eqb", help=f"one of {', '.join(METHODS)}")
    run.add_argument("--out", default=None, help="folder for curves.csv (optional)")
    run.add_argument("--smoke", action="store_true", help="tiny settings")
    add_config_options(run)
    run.set_defaults(func=command_run)
    return parser


def make_config(args: argparse.Namespace) -> ToyConfig:
    """The options given over ``--smoke``'s settings over ToyConfig's defaults."""
    return config_from_args(args, ToyConfig, SMOKE if getattr(args, "smoke", False) else {})


def writable_folder(path: str) -> str:
    if not path:
        raise UserError("--out must name a folder, got ''")
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path):
            pass
    except OSError as error:
        raise UserError(f"cannot write to output folder {path!r}: {error.strerror}") from None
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
        raise UserError(f"--workers must be >= 1, got {args.workers}")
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
    table, rows = eqb_study(make_config(args), lambda m: print(m, file=sys.stderr))
    print(table)
    save_text(out, "eqb_study.txt", table)
    lines = ["branching,policy_lr,variant,seed,auc,t90,final"]
    for r in rows:
        for seed, values in enumerate(zip(r["auc"], r["t90"], r["final"], strict=True)):
            lines.append(
                f"{r['branching']},{r['policy_lr']!r},{r['variant']},{seed},"
                + ",".join(repr(float(v)) for v in values)
            )
    save_text(out, "eqb_study.csv", "\n".join(lines))


def command_run(args: argparse.Namespace) -> None:
    from toytree.claims import auc, show_t90, t90
    from toytree.experiments import Job, collect_curves, write_curves
    from toytree.runs import train_lanes

    config = make_config(args)
    check_method(args.method)
    out = writable_folder(args.out) if args.out is not None else None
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
    return run_command("toytree", build_parser(), argv)
