"""Bad inputs end with one line and exit code 2; ``report`` and ``headline`` on synthetic runs."""

import csv
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mujoco_exp.cli import main
from mujoco_exp.demos import smoke_demos
from mujoco_exp.headline import headline, headline_table
from mujoco_exp.irl import IRLRun
from mujoco_exp.report import report
from mujoco_exp.results import load_groups
from tests.helpers.tiny_runs import ENV, TINY
from toytree.errors import UserError


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    return smoke_demos(tmp_path_factory.mktemp("cli"), ENV, episodes=2)


def fails_with(capsys, argv: list[str], needle: str) -> None:
    """Exit code 2 and one error line, the last on stderr (a progress bar may precede it)."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert [line for line in err.splitlines() if "error" in line] == [err.splitlines()[-1]]
    assert needle in err.splitlines()[-1], err


def irl_args(demos, out, *extra):
    return ["irl", "--env", ENV, "--demos", str(demos), "--out", str(out), *TINY, *extra]


def test_bad_knobs_and_files(demos, tmp_path, capsys):
    out = tmp_path / "run"
    fails_with(capsys, irl_args(demos, out, "--expert-fraction", "1.5"), "--expert-fraction")
    fails_with(capsys, irl_args(demos, out, "--expert-fraction", "-0.1"), "--expert-fraction")
    fails_with(capsys, irl_args(demos, out, "--alpha", "0"), "--alpha must be positive")
    fails_with(capsys, irl_args(demos, out, "--alpha-expert", "-1"), "--alpha-expert")
    fails_with(capsys, irl_args(demos, out, "--env", "NoSuchEnv-v0"), "unknown env id")
    fails_with(capsys, irl_args(tmp_path / "missing.npz", out), "not found")
    (tmp_path / "corrupt.npz").write_bytes(b"not a zip file")
    fails_with(capsys, irl_args(tmp_path / "corrupt.npz", out), "corrupt")
    with np.load(demos) as f:
        np.savez(tmp_path / "partial.npz", obs=f["obs"], actions=f["actions"])
    fails_with(capsys, irl_args(tmp_path / "partial.npz", out), "lack the field")
    fails_with(capsys, irl_args(demos, out, "--env", "Hopper-v5"), "dims 4/1, but Hopper-v5")
    fails_with(capsys, irl_args(demos, out, "--expert-episodes", "9"), "9 requested")
    fails_with(
        capsys,
        ["demos", "--expert", str(tmp_path / "none.pt"), "--out", str(tmp_path / "d.npz")],
        "not found",
    )
    fails_with(capsys, ["report", str(tmp_path / "nothing")], "does not exist")
    fails_with(capsys, ["report", str(tmp_path), "--iterations", "0"], "must be positive")
    fails_with(
        capsys, ["sweep", "--methods", "maxentirl:bogus", "--demos", str(demos)], "bad method"
    )
    fails_with(capsys, irl_args(demos, out, "--objective", "bogus"), "invalid choice: 'bogus'")
    fails_with(capsys, ["train-expert", "--steps", "x"], "invalid int value: 'x'")


def test_run_folder_with_other_config_is_refused(demos, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(irl_args(demos, out)) == 0
    capsys.readouterr()
    before = (out / "metrics.csv").read_bytes()
    fails_with(capsys, irl_args(demos, out, "--lr", "0.01"), "different config (differs in: lr)")
    assert (out / "metrics.csv").read_bytes() == before


def test_nan_stops_and_keeps_last_good_checkpoint(demos, tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    assert main(irl_args(demos, out)) == 0
    checkpoint = (out / "checkpoint.pt").read_bytes()
    monkeypatch.setattr(IRLRun, "update_reward", lambda self, trajs: (float("nan"), 0.0, {}))
    capsys.readouterr()
    fails_with(capsys, irl_args(demos, out, "--iterations", "2"), "diverged (reward_loss")
    assert (out / "checkpoint.pt").read_bytes() == checkpoint
    assert len((out / "metrics.csv").read_text().splitlines()) == 2  # header + iteration 1


def test_cli_process_exit_code():
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mujoco_exp",
            "train-expert",
            "--env",
            "NoSuchEnv-v0",
            "--out",
            "/tmp/never-written",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("mujoco_exp: error: unknown env id 'NoSuchEnv-v0'")
    assert "Traceback" not in proc.stderr


def synthetic_run(
    root: Path,
    bootstrap: str,
    seed: int,
    det: list[float],
    loss_q: list[float] | None = None,
    **options,
) -> None:
    run = root / f"{bootstrap}{''.join(map(str, options.values()))}_s{seed}"
    run.mkdir(parents=True)
    config = {
        "kind": "irl",
        "env": "Toy-v0",
        "objective": "maxentirl",
        "bootstrap": bootstrap,
        "expert_fraction": 0.5,
        "seed": seed,
        "demos": "none.npz",
        "reward_net": "firl",
        **options,
    }
    (run / "config.json").write_text(json.dumps(config))
    with open(run / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["iteration", "det_return_mean", "stoch_return_mean", "loss_q"])
        for i, v in enumerate(det, 1):
            w.writerow([i, v, v / 2, loss_q[i - 1] if loss_q else ""])


def test_report_iterations_to_levels(tmp_path):
    x = np.arange(1, 9)
    for seed, offset in enumerate([-5, 0, 5]):  # mean curve 10 i; per seed 10 i - 5, ...
        synthetic_run(tmp_path, "none", seed, list(10 * x + offset))
        synthetic_run(tmp_path, "erb+eqb", seed, list(30 * x + offset))
    for seed in range(5):
        synthetic_run(tmp_path, "erb", seed, list(20 * x))
    groups = load_groups([str(tmp_path)], expert_override=100.0)
    assert [g.method for g in groups] == ["maxentirl/none", "maxentirl/erb", "maxentirl/erb+eqb"]
    text = report([str(tmp_path)], str(tmp_path / "out"), expert_override=100.0)
    tables = text.split("### ")[1:]
    # 50%: none at 5 (per seed 6, 5, 5), erb at 3, erb+eqb at 2 (30 i - 5 >= 50 at i = 2)
    assert "| maxentirl/none | 3 | 5 | 6, 5, 5 | [5, 6] | - |" in tables[0]
    # erb has seeds 0-4, none 0-2: the speed-up is on the three seeds both hold
    assert (
        "| maxentirl/erb | 5 | 3 | 3, 3, 3, 3, 3 | [3, 3] | 1.67x on seeds 0, 1, 2 |" in tables[0]
    )
    assert "| maxentirl/erb+eqb | 3 | 2 | 2, 2, 2 | [2, 2] | 2.50x |" in tables[0]
    # 90%: none never (its mean tops out at 80): "> 8"; erb+eqb at 3 -> speed-up > 8/3
    assert "| maxentirl/none | 3 | > 8 | > 8, > 8, > 8 | [9, 9] (censored) | - |" in tables[2]
    assert "| maxentirl/erb+eqb | 3 | 3 | 4, 3, 3 | [3, 4] | > 2.67x |" in tables[2]
    # last 5 of 8 iterations: none's seeds average 10 * 6 + offset = 55, 60, 65
    assert "| maxentirl/none | 3 | 8 | 60 (60%) | 55, 60, 65 |" in tables[3]
    assert "| maxentirl/erb+eqb | 3 | 8 | 180 (180%) | 175, 180, 185 |" in tables[3]
    assert (tmp_path / "out" / "Toy-v0.png").exists()
    # a common budget of 4 iterations: none's mean (max 40) never reaches 50% -> "> 4"
    short = report([str(tmp_path)], str(tmp_path / "out4"), expert_override=100.0, iterations=4)
    assert (
        "| maxentirl/none | 3 | > 4 | > 4, > 4, > 4 | [5, 5] (censored) | - |"
        in (short.split("### ")[1])
    )
    assert "| maxentirl/none | 3 | 4 | 25 (25%) | 20, 25, 30 |" in short.split("### ")[4]


def test_report_stability_table_and_variant_names(tmp_path):
    # reaches 90 at iteration 2, then 2 of the remaining 4 iterations at or above it
    synthetic_run(tmp_path, "erb+eqb", 0, [50, 95, 40, 91, 20], [1, 2, 3, 4, 5])
    synthetic_run(tmp_path, "erb+eqb", 1, [95, 95, 95, 95, 95], [1, 1, 1, 1, 1])
    synthetic_run(
        tmp_path, "erb+eqb", 0, [10] * 5, [2, 4, 6, 8, 10], eqb_value="hard-max", alpha_expert=0.2
    )
    synthetic_run(tmp_path, "erb", 0, [10] * 5, reward_net="mlp", freeze_reward=True)
    groups = load_groups([str(tmp_path)], expert_override=100.0)
    assert [g.method for g in groups] == [
        "maxentirl/erb [frozen r, r(s) mlp]",
        "maxentirl/erb+eqb",
        "maxentirl/erb+eqb [hard-max, alpha_E=0.2]",
    ]
    text = report([str(tmp_path)], str(tmp_path / "out"), expert_override=100.0)
    stability = text.split("### ")[6]
    # seed 0: from iteration 2 on, 95, 40, 91, 20: 2 of 4 at >= 90; its loss grows by 1 each
    assert "| maxentirl/erb+eqb | 2 | 5 | 2, 1 | 50%, 100% | +1.000, +0.000 | 5, 1 |" in stability
    assert "| maxentirl/erb+eqb [hard-max, alpha_E=0.2] | 1 | 5 | > 5 | - | +2.000 | 10 |" in (
        stability
    )
    assert "| maxentirl/erb [frozen r, r(s) mlp] | 1 | 5 | > 5 | - | +nan | nan |" in stability
    assert (tmp_path / "out" / "Toy-v0.png").exists()


def test_report_interval_estimates(tmp_path):
    # 10 iterations; the score at budget 10 is the mean of iterations 6-10 over the expert's 100
    for seed, level in enumerate([10.0, 20.0]):
        synthetic_run(tmp_path, "none", seed, [level] * 10)
    for seed, level in enumerate([50.0, 60.0]):
        synthetic_run(tmp_path, "erb+eqb", seed, [0.0] * 5 + [level] * 5)
    text = report([str(tmp_path)], str(tmp_path / "out"), expert_override=100.0)
    intervals = text.split("### ")[5]
    # IQM of 2 seeds is their mean; every erb+eqb seed beats every none seed: P = 1
    assert "| maxentirl/none | 2 | 10 | 0.15 [0.10, 0.20] | - |" in intervals
    assert "| maxentirl/erb+eqb | 2 | 10 | 0.55 [0.50, 0.60] | 1.00 [1.00, 1.00] |" in intervals


def test_report_leaves_out_a_run_still_going_beside_finished_ones(tmp_path):
    """A committed run that a later session resumes must not cut its finished seeds short;
    a run stopped by a guard is a result and stays, and so do groups of runs all going."""
    x = np.arange(1, 9)
    for seed in (0, 1):
        synthetic_run(tmp_path, "none", seed, list(10 * x), iterations=8)
    synthetic_run(tmp_path, "none", 2, [90.0, 90.0, 90.0], iterations=8)
    synthetic_run(tmp_path, "erb", 0, [5.0, 60.0], iterations=8)
    synthetic_run(tmp_path, "erb", 1, [5.0, 5.0, 5.0], iterations=8)
    none, erb = load_groups([str(tmp_path)], expert_override=100.0)
    assert none.seeds == [0, 1] and none.det.shape == (2, 8)
    assert none.left_out == (f"{tmp_path / 'none8_s2'}: 3 of 8 iterations, still going",)
    assert erb.seeds == [0, 1] and erb.det.tolist() == [[5.0, 60.0], [5.0, 5.0]]
    assert erb.left_out == ()
    text = report([str(tmp_path)], str(tmp_path / "out"), expert_override=100.0)
    assert "| maxentirl/none | 2 | 5 | 5, 5 | [5, 5] | - |" in text  # seed 2's 90 not in it
    assert f"Left out (their groups hold finished runs):\n- {none.left_out[0]}" in text
    (tmp_path / "none8_s2" / "stopped.json").write_text('{"reason": "diverged"}')
    none, _ = load_groups([str(tmp_path)], expert_override=100.0)
    assert none.seeds == [0, 1, 2] and none.det.shape == (3, 3) and none.left_out == ()


def test_report_reads_the_expert_return_a_run_carries(tmp_path, monkeypatch):
    """A run folder keeps a copy of its demos' metadata, so report works from any directory.
    The expert level is the demonstrations' own return (the paper's Table 2), the fresh
    evaluation is kept beside it, and a file without the demonstrations' return is refused
    rather than read for the evaluation's."""
    for seed in range(2):
        synthetic_run(tmp_path, "none", seed, [10.0, 60.0])
        (tmp_path / f"none_s{seed}" / "demos.json").write_text(
            '{"demo_return_mean": 100, "expert_det_return_mean": 80}'
        )
    monkeypatch.chdir(tmp_path / "none_s0")  # config's "none.npz" does not resolve from here
    [group] = load_groups([str(tmp_path)])
    assert (group.expert, group.expert_evaluated) == (100.0, 80.0)
    text = report([str(tmp_path)], str(tmp_path / "out"))
    assert "| Toy-v0 | 100.0 | 80.0 |" in text
    assert "| Toy-v0 | maxentirl/none | 2 | 2 | 35 (35%) | 35, 35 |" in text  # 35 of 100
    seventy = text.split("### Iterations to 70% of the demonstrations' return")[1]
    assert "| Toy-v0 | maxentirl/none | 2 | > 2 | > 2, > 2 |" in seventy  # 60 < 70, not 0.7 * 80
    for seed in range(2):
        (tmp_path / f"none_s{seed}" / "demos.json").write_text('{"expert_det_return_mean": 80}')
    with pytest.raises(UserError, match="no demonstrations' return for Toy-v0"):
        load_groups([str(tmp_path)])


def test_irl_run_copies_the_demos_metadata(demos, tmp_path):
    out = tmp_path / "run"
    main(irl_args(demos, out))
    assert json.loads((out / "demos.json").read_text()) == json.loads(
        Path(demos).with_suffix(".json").read_text()
    )


def test_demo_runs_none_and_eqb_side_by_side_and_redraws(tmp_path):
    from mujoco_exp.config import DemoConfig
    from mujoco_exp.lecture_demo import demo_tasks, redraw

    config = DemoConfig(env="Toy-v0", demos=str(tmp_path / "{env}.npz"), out=str(tmp_path))
    with pytest.raises(UserError, match="Toy-v0.npz not found"):
        demo_tasks(config)
    (tmp_path / "Toy-v0.npz").write_bytes(b"")
    tasks = demo_tasks(config)
    assert [(t.bootstrap, t.iterations, t.eval_episodes) for t in tasks] == [
        ("none", 6, 5),
        ("erb+eqb", 6, 5),
    ]
    png, status = redraw(tasks, tmp_path, 3.0)
    assert status.endswith("first iteration running") and not png.exists()
    for task, det in zip(tasks, ([10.0, 20.0], [10.0, 90.0]), strict=True):
        run = Path(task.out)
        synthetic_run(run.parent, task.bootstrap, 0, det)
        (run.parent / f"{task.bootstrap}_s0").rename(run)
        (run / "demos.json").write_text('{"demo_return_mean": 100}')
    png, status = redraw(tasks, tmp_path, 30.0)
    assert "none: iteration 2, det return 20; erb+eqb: iteration 2, det return 90" in status
    assert png.stat().st_size > 0


def test_demo_refuses_a_finished_out_and_fresh_starts_it_again(tmp_path, capsys):
    from mujoco_exp.config import DemoConfig
    from mujoco_exp.lecture_demo import demo_tasks, run_demo

    (tmp_path / "Toy-v0.npz").write_bytes(b"")
    config = DemoConfig(
        env="Toy-v0", demos=str(tmp_path / "{env}.npz"), out=str(tmp_path), iterations=2
    )
    for task in demo_tasks(config):
        run = Path(task.out)
        synthetic_run(run.parent, task.bootstrap, 0, [10.0, 20.0])
        (run.parent / f"{task.bootstrap}_s0").rename(run)
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    with pytest.raises(UserError, match="already holds a finished demo"):
        run_demo(config)
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before
    # --fresh deletes the two run folders (and only them) before it starts again
    (tmp_path / "keep.txt").write_text("mine")
    with pytest.raises(UserError):  # the empty Toy-v0.npz cannot be run: it fails after
        run_demo(dataclasses.replace(config, fresh=True))
    assert (tmp_path / "keep.txt").read_text() == "mine"
    assert not any((Path(t.out) / "checkpoint.pt").exists() for t in demo_tasks(config))


def test_headline_table_beside_the_papers_numbers(tmp_path):
    x = np.arange(1, 9)
    for seed, offset in enumerate([-5, 0, 5]):  # as above: none's mean 10 i, erb+eqb's 30 i
        synthetic_run(tmp_path, "none", seed, list(10 * x + offset), env="Hopper-v5")
        synthetic_run(tmp_path, "erb+eqb", seed, list(30 * x + offset), env="Hopper-v5")
    # an old run of the plain ReLU reward net is its own method, and none's runs are not its
    # baseline
    synthetic_run(tmp_path, "erb+eqb", 0, list(30 * x), env="Hopper-v5", reward_net="mlp")
    synthetic_run(tmp_path, "none", 0, list(10 * x), env="Walker2d-v5", objective="js")
    # f-IRL's discriminator, and the older one (a config.json without disc_net) named apart
    synthetic_run(
        tmp_path, "none", 1, list(10 * x), env="Walker2d-v5", objective="js", disc_net="firl"
    )
    for run in tmp_path.iterdir():
        (run / "demos.json").write_text('{"demo_return_mean": 100, "expert_det_return_mean": 90}')
    lines = headline_table(load_groups([str(tmp_path)]))
    assert lines[0].startswith("| task | method | seeds | iterations run | 50% ours (per seed)")
    # 70%: none at 7 (per seed 8, 7, 7); the paper's 126; 90% never in 8 iterations, paper > 200
    assert lines[2] == (
        "| Hopper-v5 | MaxEntIRL | 3 | 8 | 5 (6, 5, 5) | 84 | 7 (8, 7, 7) | 126 | "
        "> 8 (all > 8) | > 200 | - | 60% (55%, 60%, 65%) | 100 (90; 3498) |"
    )
    # erb+eqb: 70% at 3 (30 i - 5 >= 70 at i = 3, per seed 3, 3, 3); 7 / 3 = 2.33x; the
    # paper's 126 / 7 = 18.00x
    assert lines[3] == (
        "| Hopper-v5 | MaxEntIRL + ERB + EQB | 3 | 8 | 2 (2, 2, 2) | 4 | 3 (3, 3, 3) | 7 | "
        "3 (4, 3, 3) | 19 | 2.33x (paper 18.00x) | 180% (175%, 180%, 185%) | 100 (90; 3498) |"
    )
    assert lines[4].startswith("| Hopper-v5 | MaxEntIRL + ERB + EQB [r(s) mlp] | 1 | 8 |")
    assert lines[4].endswith("| 3 (3) | - | 3 (3) | - | - | 180% (180%) | 100 (90; 3498) |")
    # the paper has no f-IRL table: no paper cells
    assert lines[5].startswith("| Walker2d-v5 | f-IRL JS | 1 | 8 | 5 (5) |")
    assert lines[6] == (
        "| Walker2d-v5 | f-IRL JS [disc relu] | 1 | 8 | 5 (5) | - | 7 (7) | - | > 8 (> 8) | - "
        "| - | 60% (60%) | 100 (90; 5284) |"
    )


def test_speed_up_is_on_the_seeds_both_methods_hold(tmp_path):
    """A mean over other seeds is another experiment: with MaxEntIRL on seeds 0 and 1 and
    ERB+EQB on seed 0 only, the speed-up compares seed 0 with seed 0."""
    x = np.arange(1, 9)
    synthetic_run(tmp_path, "none", 0, list(10 * x), env="Hopper-v5")  # 70 at iteration 7
    synthetic_run(tmp_path, "none", 1, list(5 * x), env="Hopper-v5")  # mean 7.5 i: never 70
    synthetic_run(tmp_path, "erb+eqb", 0, list(35 * x), env="Hopper-v5")  # 70 at iteration 2
    lines = headline_table(load_groups([str(tmp_path)], expert_override=100.0))
    # 7 / 2 on seed 0, where the unpaired means would give "> 8 / 2"
    assert "| 3.50x on seed 0 (paper 18.00x) |" in lines[3]
    synthetic_run(tmp_path, "erb", 2, list(35 * x), env="Hopper-v5")
    lines = headline_table(load_groups([str(tmp_path)], expert_override=100.0))
    assert "| n/a (no shared seed) (paper 1.52x) |" in lines[3]


def test_headline_counts_finished_runs_only(tmp_path):
    """A run still going (fewer rows than its configured iterations) would cut its group to
    its length: it is listed under the table, not counted."""
    x = np.arange(1, 9)
    for seed in (0, 1):
        synthetic_run(tmp_path, "none", seed, list(10 * x), iterations=8)
    synthetic_run(tmp_path, "erb", 0, list(10 * x[:3]), iterations=8)
    for run in tmp_path.iterdir():
        (run / "demos.json").write_text('{"demo_return_mean": 100}')
    text = headline([str(tmp_path)])
    table, _, rest = text.partition("\n\n")
    assert [line.split(" | ")[1:4] for line in table.splitlines()[2:]] == [["MaxEntIRL", "2", "8"]]
    assert rest.splitlines()[1:] == [f"- {tmp_path / 'erb8_s0'}: 3 of 8 iterations, not finished"]
    (tmp_path / "erb8_s0" / "stopped.json").write_text(
        '{"reason": "diverged", "iterations_done": 3}'
    )
    assert headline([str(tmp_path)]).endswith(": stopped after 3 of 8 iterations: diverged")
    with pytest.raises(UserError, match="no finished IRL run"):
        headline([str(tmp_path / "erb8_s0")])
