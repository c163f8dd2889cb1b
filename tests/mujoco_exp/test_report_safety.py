"""``report`` and ``headline`` never destroy (issue 34), each in its own process: no report of
empty tables over an old one, a malformed run folder skipped with one warning line, a run whose
last row was cut short not counted as finished, a full disk that leaves the old report whole."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from mujoco_exp.cli import main
from mujoco_exp.demos import smoke_demos
from tests.helpers.tiny_runs import ENV, TINY, assert_one_error_line, fill, run, snapshot


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """A study of two finished one-iteration runs (seeds 0 and 1), made once."""
    root = tmp_path_factory.mktemp("report_safety")
    demos = smoke_demos(root / "inputs", ENV, episodes=2)
    for seed in (0, 1):
        out = str(root / "study" / f"seed{seed}")
        argv = ["irl", "--env", ENV, "--demos", demos, "--out", out, *TINY, "--seed", str(seed)]
        assert main(argv) == 0
    return root / "study"


def old_report(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "report.md").write_text("the old report\n")
    (folder / f"{ENV}.png").write_bytes(b"the old figure")
    return folder


def test_a_run_that_has_not_started_never_replaces_a_report(study, tmp_path):
    waiting = tmp_path / "study" / "seed0"
    shutil.copytree(study / "seed0", waiting)
    for name in ("metrics.csv", "checkpoint.pt"):
        (waiting / name).unlink()
    out = old_report(tmp_path / "report")
    before = snapshot(out)
    done, _ = run(["report", str(tmp_path / "study"), "--out", str(out)])
    assert_one_error_line(done, "has finished an iteration: no report to write")
    assert done.stdout == ""
    assert snapshot(out) == before


def test_malformed_run_folders_are_skipped_with_one_warning_each(study, tmp_path):
    mixed = tmp_path / "study"
    shutil.copytree(study, mixed)
    broken = {
        "truncated": '{"kind": "irl", "env": "Hop',
        "a-list": "[1, 2]",
        "no-env": '{"kind": "irl", "seed": 0, "objective": "maxentirl", "bootstrap": "none"}',
    }
    for name, text in broken.items():
        (mixed / name).mkdir()
        (mixed / name / "config.json").write_text(text)
    done, _ = run(["report", str(mixed), "--out", str(tmp_path / "report")])
    assert done.returncode == 0, done.stderr
    warnings = [line for line in done.stderr.splitlines() if "warning" in line]
    assert warnings == [
        f"mujoco_exp: warning: skipping {mixed / 'a-list'}: its config.json is not a JSON object",
        f"mujoco_exp: warning: skipping {mixed / 'no-env'}: its config.json lacks env",
        f"mujoco_exp: warning: skipping {mixed / 'truncated'}: its config.json is unreadable "
        "(Unterminated string starting at: line 1 column 24 (char 23))",
    ]
    assert f"| {ENV} | maxentirl/none | 2 | 1 |" in (tmp_path / "report" / "report.md").read_text()
    done, _ = run(["headline", str(mixed)])
    assert done.returncode == 0, done.stderr
    assert len([line for line in done.stderr.splitlines() if "warning" in line]) == 3
    assert f"| {ENV} | MaxEntIRL | 2 | 1 |" in done.stdout


def test_a_run_killed_while_writing_its_last_row_is_not_finished(study, tmp_path):
    cut = tmp_path / "study"
    shutil.copytree(study, cut)
    metrics = cut / "seed1" / "metrics.csv"
    metrics.write_bytes(metrics.read_bytes()[:-9])  # its last numbers and line end are lost
    done, _ = run(["headline", str(cut)])
    assert done.returncode == 0, done.stderr
    assert f"| {ENV} | MaxEntIRL | 1 | 1 |" in done.stdout  # seed 0 only
    assert f"- {cut / 'seed1'}: 0 of 1 iterations, not finished" in done.stdout
    done, _ = run(["report", str(cut / "seed1"), "--out", str(tmp_path / "report")])
    assert_one_error_line(done, "has finished an iteration: no report to write")


def test_a_full_disk_leaves_the_old_report_whole(study, small_disk):
    out = old_report(small_disk / "report")
    fill(small_disk)
    before = snapshot(out)
    done, _ = run(["report", str(study), "--out", str(out)])
    assert_one_error_line(
        done, f"cannot write the report to {out}: No space left on device; the old report is kept"
    )
    assert snapshot(out) == before
    assert sorted(p.name for p in out.iterdir()) == [f"{ENV}.png", "report.md"]  # no temporary
