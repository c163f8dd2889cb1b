"""mujoco_exp.studies: the studies' status and cost, reruns; README's headline table."""

from __future__ import annotations

import re
from pathlib import Path

from mujoco_exp import studies

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"


def write_metrics(folder: Path, seconds: list[str]) -> None:
    folder.mkdir(parents=True)
    rows = ["iteration,det_return_mean,iteration_s"]
    rows += [f"{k + 1},1.0,{s}" for k, s in enumerate(seconds)]
    (folder / "metrics.csv").write_text("\n".join(rows) + "\n")


def test_study_status_reads_queues_as_queue_sh_does(tmp_path):
    study = tmp_path / "study"
    study.mkdir()
    (study / "queue.txt").write_text(
        "# a comment: NAME SEED FLAGS\npaper 0\npaper 1\n\n"
        "# skipped 0 --eqb-value entropy-kept\nlong 0 --bootstrap none --iterations 60\n"
    )
    write_metrics(study / "paper" / "seed0", ["40"] * 20)
    write_metrics(study / "paper" / "seed1", ["50", "60", ""])  # a row still being written
    (tmp_path / "queued-only").mkdir()
    (tmp_path / "queued-only" / "queue.txt").write_text("none 0 --iterations 5\n")
    (tmp_path / "empty").mkdir()
    (tmp_path / "finished").mkdir()
    (tmp_path / "finished" / "queue.txt").write_text("none 0 --iterations 2\n")
    write_metrics(tmp_path / "finished" / "none" / "seed0", ["40", "41"])
    runs = studies.queued_runs(study / "queue.txt")
    assert [(r.name, r.seed, r.iterations, r.rows, r.status) for r in runs] == [
        ("paper", 0, 20, 20, "done"),
        ("paper", 1, 20, 3, "partial"),
        ("long", 0, 60, 0, "not run yet"),
    ]
    by_name = {s.name: s for s in studies.study_status(tmp_path)}
    assert sorted(by_name) == [
        "finished",
        "queued-only",
        "study",
    ]  # "empty" holds neither runs nor queue
    assert by_name["study"].runs_with_results == 2
    assert [r.name for r in by_name["study"].not_run] == ["long"]
    assert by_name["queued-only"].runs_with_results == 0
    assert [(r.name, r.iterations) for r in by_name["queued-only"].not_run] == [("none", 5)]
    assert studies.committed_seconds(study) == (40 * 20 + 50 + 60, 22, 2)
    assert studies.committed_seconds(tmp_path / "empty") == (0.0, 0, 0)
    assert studies.status_rows(list(by_name.values()), seconds_per_iteration=360.0) == [
        ["finished", 1, 1, 0, 0, "-", "done"],
        ["queued-only", 0, 1, 1, 5, "0.5", "**not run yet**"],
        ["study", 2, 3, 1, 17 + 60, "7.7", "1 queued runs not run yet"],
    ]
    assert studies.studies_not_run(list(by_name.values())) == ["queued-only"]


def test_the_committed_study_folders_have_a_status():
    by_name = {s.name: s for s in studies.study_status(RESULTS / "mujoco")}
    first = by_name["Hopper-v5-mlp-reward"]
    assert first.runs_with_results == 9 and all(r.status == "done" for r in first.queued)
    stability = by_name["Hopper-v5-eqb-stability"]
    assert len(stability.queued) == len(
        [
            line
            for line in (stability.path / "queue.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")
        ]
    )


def test_rerun_configs_rebuild_each_committed_run_and_its_command_line(tmp_path):
    from mujoco_exp.cli import build_parser
    from mujoco_exp.config import IRLConfig
    from toytree.configcli import config_from_args

    hopper = RESULTS / "mujoco" / "Hopper-v5-mlp-reward"
    tasks = studies.rerun_configs(hopper, tmp_path / "hopper", ROOT)
    assert len(tasks) == len(list(hopper.glob("*/seed*/config.json")))
    first = tasks[0]
    relative = Path(first.out).relative_to(tmp_path / "hopper")
    committed = (hopper / relative / "config.json").read_text()
    assert '"reward_net"' not in committed  # these runs predate the option ...
    assert all(t.reward_net == "mlp" for t in tasks)  # ... and used the plain MLP
    assert Path(first.demos) == ROOT / "experts" / "Hopper-v5" / "demos.npz"
    smoke = studies.rerun_configs(
        RESULTS / "mujoco" / "Hopper-v5-eqb-stability",
        tmp_path / "stability",
        ROOT,
        variants={"paper", "hard-max"},
        seeds={0},
        **studies.SMOKE_IRL,
    )
    assert sorted(Path(t.out).relative_to(tmp_path / "stability").parts[0] for t in smoke) == [
        "hard-max",
        "paper",
    ]
    assert all(t.seed == 0 and t.iterations == 1 and t.reward_net == "firl" for t in smoke)
    assert all(t.disc_net == "firl" for t in [*tasks, *smoke])  # MaxEntIRL: none, the default
    js = studies.rerun_configs(RESULTS / "mujoco" / "Hopper-v5-js", tmp_path / "js", ROOT)
    assert (
        '"disc_net"'
        not in (RESULTS / "mujoco" / "Hopper-v5-js" / "none" / "seed0" / "config.json").read_text()
    )
    assert len(js) == 9 and all(t.objective == "js" and t.disc_net == "relu" for t in js)
    assert {t.eqb_value for t in smoke} == {"soft-max", "hard-max"}
    # the printed command line gives the same config back
    for task in [first, *smoke, js[0]]:
        command = studies.irl_command(task, ROOT)
        assert str(ROOT) not in command.replace(str(tmp_path), "")
        args = build_parser().parse_args(command.split()[3:])
        again = config_from_args(args, IRLConfig)
        expected = {**vars(task), "demos": str(Path(task.demos).relative_to(ROOT))}
        assert vars(again) == expected


def test_the_readme_headline_table_is_what_headline_prints_for_the_folders_it_names():
    """README.md's headline rows are `python -m mujoco_exp headline DIR ...` for the folders
    its command line names, row for row, with the runs it leaves uncounted named under them."""
    import contextlib

    from mujoco_exp.headline import headline

    readme = (ROOT / "README.md").read_text().splitlines()
    command = next(line.split() for line in readme if "python -m mujoco_exp headline" in line)
    folders = command[command.index("headline") + 1 :]
    with contextlib.chdir(ROOT):
        printed = headline(folders).splitlines()
    start = readme.index(printed[0])
    assert readme[start : start + len(printed)] == printed
    assert not readme[start + len(printed)].startswith(("|", "- "))  # nothing stale under it


def test_both_expert_tables_show_every_shipped_experts_measured_returns():
    """Each experts/ENV/demos.json has a row in README.md's and experts/README.md's expert
    tables, with its demonstrations' average return (the level of every table, the paper's
    Table 2) and its deterministic and stochastic returns as ``demos`` measured them."""
    import json

    tables = []
    for name in ("README.md", "experts/README.md"):
        lines = (ROOT / name).read_text().splitlines()
        [start] = [
            k for k, line in enumerate(lines) if line.startswith("| env |") and "stoch" in line
        ]
        end = next(k for k in range(start, len(lines)) if not lines[k].startswith("|"))
        tables.append(lines[start:end])
    shipped = sorted(ROOT.glob("experts/*/demos.json"))
    assert len(shipped) >= 4
    for path in shipped:
        meta = json.loads(path.read_text())
        expected = [
            f"{meta[f'{kind}_return_mean']:.1f} +- {meta[f'{kind}_return_std']:.1f}"
            for kind in ("demo", "expert_det", "expert_stoch")
        ]
        for table in tables:
            [row] = [line for line in table if line.startswith(f"| {meta['env']} |")]
            assert [cell.strip() for cell in row.strip("|").split("|")][-3:] == expected, row


def test_every_study_folder_is_env_study_variant_seed():
    """One layout for every study under results/mujoco: ENV[-STUDY]/VARIANT/seedSEED/..., with
    the study's README, queue and shared files at its top and its tables under report/."""
    from gymnasium.envs.registration import registry

    folders = [p for p in (RESULTS / "mujoco").iterdir() if p.is_dir()]
    assert len(folders) >= 13
    for study in folders:
        name = re.fullmatch(r"([A-Za-z0-9]+-v\d+)((?:-[a-z0-9]+)*)", study.name)
        assert name and name[1] in registry, study.name
        assert (study / "README.md").exists(), study.name
        for path in study.rglob("*"):
            parts = path.relative_to(study).parts
            if path.is_dir() or len(parts) == 1 or parts[0] == "report" or parts[0][0] == ".":
                continue
            assert len(parts) >= 3 and re.fullmatch(r"seed\d+", parts[1]), path
