"""Run folders that cannot be mixed, overwritten or lost (issue 34), each command in its own
process: a run's identity (config, demos content, command, seed) in its folder and in every
checkpoint; one writer per folder; rows that follow their header; a full disk."""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import torch

from mujoco_exp.cli import main
from mujoco_exp.demos import smoke_demos
from mujoco_exp.demos_file import FIELDS
from mujoco_exp.integrity import FolderLock, content_hash
from tests.helpers.tiny_runs import ENV, ROOT, TINY, assert_one_error_line, fill, run, snapshot


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Demos (and the expert run that made them), a finished one-iteration run of seed 0 and
    one of seed 1, made once."""
    root = tmp_path_factory.mktemp("run_safety")
    demos = smoke_demos(root, ENV, episodes=2)
    for seed in (0, 1):
        out = str(root / f"seed{seed}")
        assert (
            main(["irl", "--env", ENV, "--demos", demos, "--out", out, *TINY, "--seed", str(seed)])
            == 0
        )
    return root


def irl(demos: str | Path, out: str | Path, *extra: str) -> list[str]:
    return ["irl", "--env", ENV, "--demos", str(demos), "--out", str(out), *TINY, *extra]


def copy_run(folder: Path, tmp_path: Path, name: str) -> Path:
    shutil.copytree(folder / "seed0", tmp_path / name)
    return tmp_path / name


def strip_identity(checkpoint: Path) -> None:
    """The checkpoint as code made before identities wrote it."""
    state = torch.load(checkpoint, weights_only=False)
    del state["identity"]
    torch.save(state, checkpoint)


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def write_csv(path: Path, columns: list[str], rows: list[dict[str, str]]) -> None:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    path.write_text(buf.getvalue())


TIMING = ("sac_s", "iteration_s")  # wall-clock columns: the only ones two runs may differ in


def test_foreign_inputs_are_refused_and_nothing_is_written(folder, tmp_path):
    demos = folder / "demos.npz"

    def other_seed(run_dir: Path) -> None:
        shutil.copy(folder / "seed1" / "checkpoint.pt", run_dir / "checkpoint.pt")

    def other_command(run_dir: Path) -> None:
        shutil.copy(folder / "expert" / "checkpoint.pt", run_dir / "checkpoint.pt")

    def old_other_command(run_dir: Path) -> None:  # a folder and checkpoint of older code
        (run_dir / "identity.json").unlink()
        other_command(run_dir)
        strip_identity(run_dir / "checkpoint.pt")

    def old_other_seed(run_dir: Path) -> None:  # older code: the seed is in the rng's state
        (run_dir / "identity.json").unlink()
        other_seed(run_dir)
        strip_identity(run_dir / "checkpoint.pt")

    def no_identity(run_dir: Path) -> None:
        strip_identity(run_dir / "checkpoint.pt")

    def other_config(run_dir: Path) -> None:  # a checkpoint of a run with another lr
        state = torch.load(run_dir / "checkpoint.pt", weights_only=False)
        state["identity"]["config"]["lr"] = 0.5
        torch.save(state, run_dir / "checkpoint.pt")

    cases = [
        (other_seed, "belongs to another run (differs in: seed 1, this run's 0)"),
        (other_command, "was written by 'expert', not by 'irl'; nothing was changed"),
        (old_other_command, "was written by another command (it holds no 'irl' state)"),
        (old_other_seed, "holds the random stream of another seed than 0 (it is another run's)"),
        (no_identity, "carries no identity, so it is not this run's"),
        (other_config, "belongs to another run (differs in: config lr)"),
    ]
    dirs, befores = [], []
    for k, (change, _) in enumerate(cases):
        run_dir = copy_run(folder, tmp_path, f"case{k}")
        change(run_dir)
        dirs.append(run_dir)
        befores.append(snapshot(run_dir))
    with ThreadPoolExecutor(len(cases)) as pool:
        # --iterations 2 would cut rows and rewrite config.json if the run could continue
        results = list(pool.map(lambda d: run(irl(demos, d, "--iterations", "2")), dirs))
    for (_, needle), run_dir, before, (done, seconds) in zip(
        cases, dirs, befores, results, strict=True
    ):
        assert_one_error_line(done, f"checkpoint {run_dir / 'checkpoint.pt'}")
        assert needle in done.stderr, done.stderr
        assert snapshot(run_dir) == before
        assert seconds < 60


def test_demos_changed_at_the_same_path_are_refused(folder, tmp_path):
    demos = tmp_path / "demos.npz"
    shutil.copy(folder / "demos.npz", demos)
    shutil.copy(folder / "demos.json", tmp_path / "demos.json")
    out = tmp_path / "run"
    assert run(irl(demos, out))[0].returncode == 0
    with np.load(demos) as f:
        data = {k: f[k].copy() for k in FIELDS}
    data["obs"][0, 0] += 0.01  # re-recorded: one number differs
    np.savez(demos, **data)
    before = snapshot(out)
    done, _ = run(irl(demos, out, "--iterations", "2"))
    assert_one_error_line(
        done, "holds a run made from other inputs (differs in: demos_sha256 (the demos file's"
    )
    assert snapshot(out) == before


def test_the_demos_hash_is_of_their_content_not_their_file():
    rng = np.random.default_rng(0)
    data = {"obs": rng.normal(size=(5, 3)).astype(np.float32), "episode": np.zeros(5, np.int32)}
    plain, packed = io.BytesIO(), io.BytesIO()
    np.savez(plain, **data)
    np.savez_compressed(packed, **data)
    assert plain.getvalue() != packed.getvalue()
    plain.seek(0)
    packed.seek(0)
    with np.load(plain) as a, np.load(packed) as b:
        assert content_hash(dict(a)) == content_hash(dict(b)) == content_hash(data)
    changed = {**data, "obs": data["obs"] + np.float32(1e-3)}
    assert content_hash(changed) != content_hash(data)
    as_float64 = {**data, "obs": data["obs"].astype(np.float64)}  # same values, other dtype
    assert content_hash(as_float64) != content_hash(data)


def test_a_folder_from_before_identities_resumes_bit_for_bit_and_records_it(folder, tmp_path):
    old = copy_run(folder, tmp_path, "old")
    (old / "identity.json").unlink()
    strip_identity(old / "checkpoint.pt")
    demos = folder / "demos.npz"
    with ThreadPoolExecutor(2) as pool:
        resumed, fresh = pool.map(
            lambda args: run(irl(demos, *args, "--iterations", "2")),
            [(old,), (tmp_path / "fresh",)],
        )
    assert resumed[0].returncode == 0, resumed[0].stderr
    assert fresh[0].returncode == 0, fresh[0].stderr
    assert (old / "identity.json").read_text() == (tmp_path / "fresh" / "identity.json").read_text()
    assert torch.load(old / "checkpoint.pt", weights_only=False)["identity"]["seed"] == 0
    _, old_rows = read_csv(old / "metrics.csv")
    _, fresh_rows = read_csv(tmp_path / "fresh" / "metrics.csv")
    assert [r["iteration"] for r in old_rows] == ["1", "2"]
    for a, b in zip(old_rows, fresh_rows, strict=True):
        assert {k: v for k, v in a.items() if k not in TIMING} == {
            k: v for k, v in b.items() if k not in TIMING
        }


def test_a_second_writer_is_refused_at_once(folder, tmp_path):
    run_dir = copy_run(folder, tmp_path, "run")
    before = snapshot(run_dir)
    lock = FolderLock(run_dir)  # this process is the folder's writer now
    try:
        done, seconds = run(irl(folder / "demos.npz", run_dir, "--iterations", "2"))
        assert_one_error_line(done, f"{run_dir} is being written by another process")
        assert seconds < 60
        assert snapshot(run_dir) == before
        migrated, _ = run(["migrate-metrics", str(run_dir), "--add", "x"])
        assert_one_error_line(migrated, "is being written by another process")
    finally:
        lock.release()
    done, _ = run(irl(folder / "demos.npz", run_dir, "--iterations", "2"))
    assert done.returncode == 0, done.stderr
    assert [r["iteration"] for r in read_csv(run_dir / "metrics.csv")[1]] == ["1", "2"]


def test_two_processes_on_one_out_write_each_row_once(folder, tmp_path):
    out = tmp_path / "run"
    argv = [
        sys.executable,
        "-m",
        "mujoco_exp",
        *irl(folder / "demos.npz", out, "--iterations", "3"),
    ]
    procs = [
        subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    outcomes = [(p.wait(timeout=180), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    codes = sorted(code for code, _ in outcomes)
    assert codes in ([0, 0], [0, 2]), outcomes  # [0, 0]: the second came after the first ended
    for code, err in outcomes:
        if code == 2:
            assert err.strip().splitlines()[-1].startswith("mujoco_exp: error: ")
            assert "is being written by another process" in err
    assert [r["iteration"] for r in read_csv(out / "metrics.csv")[1]] == ["1", "2", "3"]


def test_sweep_refuses_a_run_named_twice(folder, tmp_path):
    common = ["--envs", ENV, "--demos", str(folder / "demos.npz"), "--out", str(tmp_path / "s")]
    cases = [
        (["--seeds", "0,0"], "seed 0); list each once"),
        (["--methods", "maxentirl:none,maxentirl:none"], "method maxentirl:none, seed 0"),
        (["--envs", f"{ENV},{ENV}", "--seeds", "3"], f"env {ENV}, method"),
    ]
    with ThreadPoolExecutor(len(cases)) as pool:
        results = list(pool.map(lambda c: run(["sweep", *common, *c[0], *TINY]), cases))
    for (_, needle), (done, _) in zip(cases, results, strict=True):
        assert_one_error_line(done, "the sweep names the run")
        assert needle in done.stderr
    assert not (tmp_path / "s").exists()


def test_rows_follow_their_header_and_a_missing_column_is_migrated(folder, tmp_path):
    demos = folder / "demos.npz"
    columns, rows = read_csv(folder / "seed0" / "metrics.csv")
    reordered = copy_run(folder, tmp_path, "reordered")
    write_csv(reordered / "metrics.csv", columns[::-1], rows)
    older = copy_run(folder, tmp_path, "older")  # an older version wrote no alpha column
    write_csv(older / "metrics.csv", [c for c in columns if c != "alpha"], rows)
    before = snapshot(older)
    with ThreadPoolExecutor(2) as pool:
        (done_reordered, _), (done_older, _) = pool.map(
            lambda d: run(irl(demos, d, "--iterations", "2")), [reordered, older]
        )
    assert done_reordered.returncode == 0, done_reordered.stderr
    header, got = read_csv(reordered / "metrics.csv")
    assert header == columns[::-1]
    assert got[0] == rows[0]
    assert got[1]["iteration"] == "2" and got[1]["env_steps"] == "80"
    assert got[1]["alpha"] == rows[0]["alpha"]  # SAC's fixed alpha, under its own name

    assert_one_error_line(
        done_older,
        f"{older / 'metrics.csv'} has no column alpha, which this version writes",
    )
    assert f"python -m mujoco_exp migrate-metrics {older} --add alpha" in done_older.stderr
    # The iteration trained, then was refused: no row, checkpoint or reward snapshot written;
    # config.json holds the grown budget, as after any resume.
    after = snapshot(older)
    assert after.pop("config.json") != before.pop("config.json")
    assert after == before
    assert json.loads((older / "config.json").read_text())["iterations"] == 2
    migrated, _ = run(["migrate-metrics", str(older), "--add", "alpha"])
    assert migrated.returncode == 0, migrated.stderr
    header, got = read_csv(older / "metrics.csv")
    assert header[-1] == "alpha" and got[0]["alpha"] == ""
    assert {k: v for k, v in got[0].items() if k != "alpha"} == {
        k: v for k, v in rows[0].items() if k != "alpha"
    }
    again, _ = run(["migrate-metrics", str(older), "--add", "alpha"])
    assert_one_error_line(again, "has the column alpha already")
    done, _ = run(irl(demos, older, "--iterations", "2"))
    assert done.returncode == 0, done.stderr
    _, got = read_csv(older / "metrics.csv")
    assert [r["iteration"] for r in got] == ["1", "2"] and got[1]["alpha"] == rows[0]["alpha"]


def test_a_full_disk_is_one_line_and_leaves_the_run_whole(folder, small_disk):
    run_dir = small_disk / "run"
    shutil.copytree(folder / "seed0", run_dir)
    fill(small_disk)
    before = snapshot(run_dir)
    done, _ = run(irl(folder / "demos.npz", run_dir, "--iterations", "2"))
    assert_one_error_line(done, f"cannot write {run_dir}/")
    assert "No space left on device; the old file is kept" in done.stderr
    assert snapshot(run_dir) == before
    assert not list(run_dir.rglob("*.tmp"))


def test_a_full_disk_during_a_minari_export_leaves_no_half_dataset(folder, small_disk):
    fill(small_disk)
    argv = ["demos", "--from-demos", str(folder / "demos.npz"), "--export-minari"]
    done = subprocess.run(
        [sys.executable, "-m", "mujoco_exp", *argv, "mujoco_exp/full-disk/expert-v0"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=180,
        env={**os.environ, "MINARI_DATASETS_PATH": str(small_disk / "minari")},
    )
    assert_one_error_line(done, "cannot write the Minari dataset mujoco_exp/full-disk/expert-v0")
    assert "nothing of it is left" in done.stderr
    assert not list((small_disk / "minari").rglob("*.hdf5"))
