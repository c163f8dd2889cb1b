"""Command line: ``python -m mujoco_exp COMMAND``, one of train-expert, demos, irl, transfer,
reward-states, reward-quality, sweep, report, headline, posture, demo.

Every bad input ends with one line on stderr and exit code 2 (no traceback); a bug shows its
traceback (``toytree.configcli.run_cli``, the policy of ``python -m toytree`` too).
"""

from __future__ import annotations

import argparse

from mujoco_exp.config import (
    DemoConfig,
    DemosConfig,
    ExpertConfig,
    IRLConfig,
    TransferConfig,
    validate,
)
from toytree.configcli import (
    Parser,
    comma_separated,
    config_from_args,
    finite_float,
    run_command,
)
from toytree.configcli import add_config_options as add_arguments
from toytree.errors import UserError


def _train_expert(args: argparse.Namespace) -> None:
    config = config_from_args(args, ExpertConfig)
    validate(config)  # before the import of torch: a bad flag is refused at once
    from mujoco_exp.expert import train_expert

    run = train_expert(config)
    print(f"expert run in {run.path}")


def _demos(args: argparse.Namespace) -> None:
    config = config_from_args(args, DemosConfig)
    validate(config)  # before the import of torch: a bad flag is refused at once
    from mujoco_exp.demos import record_demos

    if config.export_minari:  # a bad or taken name is refused before any rollout
        from mujoco_exp.minari_io import check_new_dataset_id

        check_new_dataset_id(config.export_minari)
    if not config.from_demos:
        meta = record_demos(config)
        print(
            f"{meta['transitions']} transitions in {config.out}; their return "
            f"{meta['demo_return_mean']:.1f} +- {meta['demo_return_std']:.1f} (the level of "
            "every report); expert deterministic return "
            f"{meta['expert_det_return_mean']:.1f} +- {meta['expert_det_return_std']:.1f}, "
            f"stochastic {meta['expert_stoch_return_mean']:.1f} +- "
            f"{meta['expert_stoch_return_std']:.1f} ({meta['eval_episodes']} episodes each)"
        )
    if config.export_minari:
        from mujoco_exp.minari_io import export_minari

        folder = export_minari(config.from_demos or config.out, config.export_minari)
        print(f"Minari dataset {config.export_minari} in {folder}")


def _irl(args: argparse.Namespace) -> None:
    config = config_from_args(args, IRLConfig)
    validate(config)  # before the import of torch: a bad flag is refused at once
    from mujoco_exp.irl import run_irl

    run = run_irl(config)
    print(f"irl run in {run.path}")


def _transfer(args: argparse.Namespace) -> None:
    config = config_from_args(args, TransferConfig)
    validate(config)  # before the import of torch: a bad flag is refused at once
    from mujoco_exp.transfer import run_transfer

    run = run_transfer(config)
    print(f"transfer run in {run.path}")


SWEEP_GRID = ("env", "seed", "objective", "bootstrap", "demos", "out")


def _sweep(args: argparse.Namespace) -> None:
    from mujoco_exp.sweep import make_tasks, parse_methods, sweep

    base = config_from_args(args, IRLConfig, exclude=SWEEP_GRID)
    if args.jobs < 0:
        raise UserError(f"--jobs must be >= 0, got {args.jobs}")
    tasks = make_tasks(
        base, args.envs.split(","), parse_methods(args.methods), args.seeds, args.demos, args.out
    )
    errors = sweep(tasks, args.backend, args.jobs, args.address)
    if errors:
        raise UserError(f"{len(errors)} of {len(tasks)} runs failed; first: {errors[0]}")
    print(f"{len(tasks)} runs in {args.out}")


def _report(args: argparse.Namespace) -> None:
    from mujoco_exp.report import report
    from mujoco_exp.results import find_runs
    from mujoco_exp.transfer import transfer_report

    transfer = transfer_report(args.runs, args.out, args.expert_return)
    if transfer is None:
        print(report(args.runs, args.out, args.expert_return, args.iterations))
        return
    print(transfer)
    try:
        find_runs(args.runs)
    except UserError:
        return  # transfer runs alone
    print()
    print(report(args.runs, args.out, args.expert_return, args.iterations))


def _reward_states(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UserError(f"--episodes must be positive, got {args.episodes}")
    from mujoco_exp.reward_quality import build_state_set

    counts = build_state_set(args.env, args.demos, args.middling_actor, args.out, args.episodes)
    print(f"{sum(counts.values())} states in {args.out}: {counts}")


def _reward_quality(args: argparse.Namespace) -> None:
    from mujoco_exp.reward_quality import quality_table

    print("\n".join(quality_table(args.runs, args.states)))


def _headline(args: argparse.Namespace) -> None:
    from mujoco_exp.headline import headline

    print(headline(args.studies))


def _migrate_metrics(args: argparse.Namespace) -> None:
    from mujoco_exp.run_folder import migrate_metrics

    columns = [c.strip() for c in args.add.split(",")]
    print(f"{migrate_metrics(args.run, columns)}: added {', '.join(columns)}")


def _posture(args: argparse.Namespace) -> None:
    if args.episodes < 1:
        raise UserError(f"--episodes must be positive, got {args.episodes}")
    from mujoco_exp.posture import actor_posture

    for episode, row in enumerate(actor_posture(args.actor, args.episodes)):
        print(f"episode {episode}: {row}")


def _demo(args: argparse.Namespace) -> None:
    from mujoco_exp.lecture_demo import print_status, run_demo

    png = run_demo(config_from_args(args, DemoConfig), print_status)
    print(f"demo finished; final plot {png}")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="python -m mujoco_exp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    p = sub.add_parser("train-expert", help="train SAC on the true reward (resumable)")
    add_arguments(p, ExpertConfig)
    p.set_defaults(func=_train_expert)
    p = sub.add_parser("demos", help="roll a trained expert out into a demonstration file")
    add_arguments(p, DemosConfig)
    p.set_defaults(func=_demos)
    p = sub.add_parser("irl", help="MaxEntIRL / f-IRL with ERB and EQB (resumable)")
    add_arguments(p, IRLConfig)
    p.set_defaults(func=_irl)
    p = sub.add_parser("transfer", help="fresh SAC on a frozen reward snapshot (resumable)")
    add_arguments(p, TransferConfig)
    p.set_defaults(func=_transfer)
    p = sub.add_parser("sweep", help="env x method x seed IRL runs in parallel processes")
    p.add_argument("--envs", default="Hopper-v5", help="comma-separated env ids")
    p.add_argument(
        "--methods",
        default="maxentirl:none,maxentirl:erb,maxentirl:erb+eqb",
        help="comma-separated OBJECTIVE:BOOTSTRAP pairs",
    )
    p.add_argument(
        "--seeds",
        default=[0, 1, 2],
        type=comma_separated(int, "integers"),
        help="comma-separated seeds (default: 0,1,2)",
    )
    p.add_argument(
        "--demos",
        default="experts/{env}/demos.npz",
        help="demonstrations; {env} is replaced by the env id",
    )
    p.add_argument("--out", default="runs/sweep", help="root of the run folders")
    p.add_argument("--jobs", type=int, default=0, help="parallel runs (0: the core count)")
    p.add_argument("--backend", default="local", help="execution backend: local or ray")
    p.add_argument(
        "--address",
        default="",
        help="ray: cluster address, auto or the head's HOST:PORT (GCS port, 6379 unless "
        "set); default a local Ray",
    )
    add_arguments(p, IRLConfig, exclude=SWEEP_GRID)
    p.set_defaults(func=_sweep)
    p = sub.add_parser("report", help="curves and iterations-to-X%% tables of IRL runs")
    p.add_argument("runs", nargs="+", help="run folders, or folders holding run folders")
    p.add_argument("--out", default="results/mujoco/report", help="folder of figures + table")
    p.add_argument(
        "--expert-return",
        type=finite_float,
        default=None,
        help="the expert level that shares are shares of (default: the demonstrations' "
        "average return, from the demos' .json)",
    )
    p.add_argument(
        "--iterations",
        type=int,
        default=None,
        help="read only each run's first N iterations (compare at a common budget)",
    )
    p.set_defaults(func=_report)
    p = sub.add_parser("reward-states", help="the fixed state set that reward-quality reads")
    p.add_argument("--env", default="Hopper-v5", help="gymnasium MuJoCo env id")
    p.add_argument("--demos", required=True, help="demonstrations .npz: the expert's states")
    p.add_argument("--middling-actor", required=True, help="actor.pt of a middling policy")
    p.add_argument("--episodes", type=int, default=5, help="middling episodes (random: 20x)")
    p.add_argument("--out", required=True, help="state set NAME.npz (NAME.json beside it)")
    p.set_defaults(func=_reward_states)
    p = sub.add_parser("reward-quality", help="correlations of reward snapshots with the task's")
    p.add_argument("runs", nargs="+", help="IRL run folders, or folders holding them")
    p.add_argument("--states", required=True, help="state set written by reward-states")
    p.set_defaults(func=_reward_quality)
    p = sub.add_parser("headline", help="one table of every task, beside the paper's numbers")
    p.add_argument("studies", nargs="+", help="study folders (or run folders) to tabulate")
    p.set_defaults(func=_headline)
    p = sub.add_parser(
        "migrate-metrics", help="add columns to a run's metrics.csv that an older version lacks"
    )
    p.add_argument("run", help="a run folder")
    p.add_argument(
        "--add", required=True, help="comma-separated column names (empty in the rows it holds)"
    )
    p.set_defaults(func=_migrate_metrics)
    p = sub.add_parser("posture", help="how much of an episode an expert spends on its back")
    p.add_argument("actor", help="an actor.pt written by train-expert")
    p.add_argument("--episodes", type=int, default=3, help="deterministic episodes (default: 3)")
    p.set_defaults(func=_posture)
    p = sub.add_parser("demo", help="live lecture demo: none vs erb+eqb side by side")
    add_arguments(p, DemoConfig)
    p.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    interrupted = "interrupted; the last checkpoint is kept"
    return run_command("mujoco_exp", build_parser(), argv, interrupted)
