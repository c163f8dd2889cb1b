"""The command line: figures --smoke end to end, claims on known curves, every bad input."""

import os
import subprocess
import sys

import numpy as np
import pytest

from toytree.cli import main
from toytree.experiments import Curves, read_curves, write_curves

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def toytree(*args, cwd=ROOT):
    return subprocess.run(
        [sys.executable, "-m", "toytree", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


def test_figures_smoke_end_to_end(tmp_path):
    done = toytree("figures", "--smoke", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    for name in ("tree_mdp.png", "shaky_hands.png", "curves.csv"):
        assert (tmp_path / name).stat().st_size > 1000
    curves = read_curves(str(tmp_path / "curves.csv"))
    # 2 branchings x 3 eta_pi x 3 methods + 4 shaky methods, 2 seeds, 21 iterations each
    assert curves.returns.shape == ((18 + 4) * 2, 21)
    assert sorted(set(curves.experiment)) == ["shaky", "tree"]
    header = (tmp_path / "curves.csv").read_text().splitlines()[0]
    assert header == "experiment,branching,depth,shaky,policy_lr,method,seed,iteration,return"
    claims = toytree("claims", "--from", str(tmp_path))
    assert claims.returncode == 0, claims.stderr
    assert claims.stdout.count("-> PASS") + claims.stdout.count("-> FAIL") == 4
    assert (tmp_path / "claims.txt").read_text().strip() == claims.stdout.strip()


def step_curves(reach: dict, plateau: dict, budget: int = 100) -> Curves:
    """Curves that sit at 0.1 and jump to the expert's return 6 at iteration reach[...] (never
    if None), and shaky curves flat at plateau[method]."""
    rows = {
        k: [] for k in ("experiment", "branching", "depth", "shaky", "policy_lr", "method", "seed")
    }
    returns = []
    for (b, lr, method), t in reach.items():
        for seed in range(3):
            curve = np.full(budget + 1, 0.1)
            if t is not None:
                curve[t + seed :] = 6.0
            returns.append(curve)
            for key, value in zip(rows, ("tree", b, 6, 0.0, lr, method, seed), strict=True):
                rows[key].append(value)
    for method, level in plateau.items():
        for seed in range(3):
            returns.append(np.full(budget + 1, level + 0.01 * seed))
            for key, value in zip(rows, ("shaky", 10, 6, 0.2, 0.01, method, seed), strict=True):
                rows[key].append(value)
    return Curves(
        rows["experiment"],
        np.array(rows["branching"]),
        np.array(rows["depth"]),
        np.array(rows["shaky"]),
        np.array(rows["policy_lr"]),
        rows["method"],
        np.array(rows["seed"]),
        np.array(returns),
    )


def synthetic(eqb_small_lr: int, bc_plateau: float) -> Curves:
    reach = {}
    for b, base in ((10, 60), (15, None)):
        for lr, eqb in ((1e-4, eqb_small_lr), (1e-3, 30), (1e-2, 35)):
            reach[(b, lr, "erb+eqb")] = eqb
            reach[(b, lr, "erb")] = 40
            reach[(b, lr, "maxentirl")] = base
    return step_curves(reach, {"bc": bc_plateau, "maxentirl": 4.0, "erb": 5.0, "erb+eqb": 5.0})


@pytest.mark.parametrize(
    "eqb_small_lr, bc_plateau, verdicts",
    [(20, 3.0, ["PASS"] * 4), (35, 5.5, ["FAIL", "FAIL", "PASS", "FAIL"])],
)
def test_claims_on_known_curves(tmp_path, capsys, eqb_small_lr, bc_plateau, verdicts):
    write_curves(synthetic(eqb_small_lr, bc_plateau), str(tmp_path / "curves.csv"))
    assert main(["claims", "--from", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    found = [line.split("-> ")[1] for line in out.splitlines() if "-> " in line]
    assert found == verdicts
    if verdicts[0] == "PASS":
        # per seed 20, 21, 22: mean 21, the bootstrap interval of the mean spans the seeds
        assert (
            "T90 erb+eqb 21 +- 1 [20, 22], erb 41 +- 1 [40, 42], maxentirl 61 +- 1 [60, 62]" in out
        )


BAD = [
    (["run", "--branching", "1"], "branching"),
    (["run", "--depth", "0"], "depth"),
    (["run", "--shaky", "1.0"], "shaky"),
    (["run", "--shaky", "-0.5"], "shaky"),
    (["run", "--policy-lr", "-1e-3"], "policy-lr"),
    (["run", "--q-lr", "-1"], "q-lr"),
    (["run", "--reward-lr", "nan"], "reward-lr"),
    (["run", "--method", "dagger"], "unknown method"),
    (["run", "--iterations", "0"], "iterations"),
    (["run", "--branching", "ten"], "invalid int"),
    (["run", "--no-such-knob", "1"], "unrecognized"),
    (["figures", "--out", "/proc/toytree-cannot-write", "--smoke"], "cannot write"),
    (["claims", "--from", "/nonexistent-folder"], "no curves file"),
    (["run", "--policy-lr", "1e300", "--iterations", "3", "--seeds", "1"], "NaN"),
    ([], "required"),
    (["run", "--policy-lr", "nan"], "argument --policy-lr: must be a finite number, got 'nan'"),
    (["run", "--policy-lr=-inf"], "argument --policy-lr: must be a finite number"),
    (["run", "--horizon", "0"], "horizon must be an integer >= depth (6), got 0"),
    (["run", "--shaky", "1.5"], "shaky must be in [0, 1), got 1.5"),
    (["run", "--method", "foo"], "unknown method 'foo'"),
    (["run", "--gamma", "1.5"], "gamma must be in [0, 1], got 1.5"),
    (["run", "--seeds", "0"], "seeds must be an integer >= 1, got 0"),
    (["run", "--reward-weighting", "x"], "argument --reward-weighting: invalid choice: 'x'"),
    (["run", "--out", ""], "--out must name a folder, got ''"),
    (["figures", "--out", "", "--smoke"], "--out must name a folder, got ''"),
    (["figures", "--out", "pyproject.toml", "--smoke"], "cannot write to output folder"),
    (["figures", "--grid-branchings", "10", "x"], "argument --grid-branchings: invalid int"),
    (["figures", "--workers", "0", "--smoke", "--out", "/proc/nope"], "cannot write"),
]


def test_bad_input_is_one_line_and_exit_code_2():
    """Every case in its own process, all started at once (each pays the imports)."""
    running = [
        subprocess.Popen(
            [sys.executable, "-m", "toytree", *args],
            cwd=ROOT,
            text=True,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        for args, _ in BAD
    ]
    for (args, message), process in zip(BAD, running, strict=True):
        stdout, stderr = process.communicate(timeout=120)
        assert process.returncode == 2, (args, stderr)
        assert "Traceback" not in stderr and len(stderr.strip().splitlines()) == 1, (args, stderr)
        assert message in stderr and stdout == "", (args, stderr)


def test_a_bug_keeps_its_traceback(monkeypatch):
    """Only bad input becomes one line: any other exception is ours and propagates."""
    import toytree.cli

    def bug(args):
        raise ValueError("a bug, not bad input")

    monkeypatch.setattr(toytree.cli, "command_run", bug)
    with pytest.raises(ValueError, match="a bug"):
        main(["run"])


def test_a_reader_that_leaves_early_gets_no_traceback():
    """``python -m ... | head``: the pipe closes under a long print; exit 1, nothing on stderr."""
    code = "import sys; from toytree.configcli import run_cli; "
    code += "sys.exit(run_cli('x', lambda: print('row\\n' * 100_000)))"
    writer = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert writer.stdout.read(4) == b"row\n"
    writer.stdout.close()
    assert writer.wait(timeout=60) == 1
    assert writer.stderr.read() == b""


def test_corrupt_curves_are_rejected(tmp_path):
    (tmp_path / "curves.csv").write_text("experiment,branching\nnonsense\n")
    done = toytree("claims", "--from", str(tmp_path))
    assert done.returncode == 2 and "not a toytree curves.csv" in done.stderr
    header = "experiment,branching,depth,shaky,policy_lr,method,seed,iteration,return\n"
    (tmp_path / "curves.csv").write_text(header + "tree,10,6,0,0.01,erb,0,0,abc\n")
    done = toytree("claims", "--from", str(tmp_path))
    assert done.returncode == 2 and "corrupt" in done.stderr


def test_failed_run_keeps_previous_results(tmp_path):
    (tmp_path / "curves.csv").write_text("previous results\n")
    done = toytree(
        "figures",
        "--smoke",
        "--out",
        str(tmp_path),
        "--policy-lr",
        "1e300",
        "--grid-policy-lrs",
        "1e300",
        "--shaky-policy-lr",
        "1e300",
    )
    assert done.returncode == 2 and "NaN" in done.stderr
    assert (tmp_path / "curves.csv").read_text() == "previous results\n"
    assert sorted(os.listdir(tmp_path)) == ["curves.csv"]  # no staging leftovers


def test_sensitivity_table_reruns_and_cuts():
    from toytree.config import ToyConfig
    from toytree.sensitivity import VARIANTS, sensitivity_table

    config = ToyConfig(iterations=10, sac_updates=1, rollouts=2, eval_episodes=8, depth=3)
    chosen = (VARIANTS[0], next(v for v in VARIANTS if v[1] == "cut"),
              next(v for v in VARIANTS if v[1] == "shaky"))  # fmt: skip
    logged = []
    table = sensitivity_table(config, range(2), 1, logged.append, chosen).splitlines()
    assert len(table) == 4 and len(logged) == 3
    assert table[0].split()[-4:] == ["(a)", "(b)", "(c)", "(d)"]
    assert all(row.split()[-4:] and set(row.split()[-4:]) <= {"PASS", "FAIL"} for row in table[1:])


@pytest.mark.parametrize("script, module", [("toytree", "toytree"), ("mujoco-exp", "mujoco_exp")])
def test_console_scripts_are_the_module_command_lines(script, module):
    """``toytree`` and ``mujoco-exp`` on the PATH (pyproject's [project.scripts])."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    path = shutil.which(script) or str(Path(sys.executable).parent / script)
    assert Path(path).exists(), f"{script} is not installed next to {sys.executable}"
    by_script = subprocess.run([path, "--help"], capture_output=True, text=True)
    by_module = subprocess.run(
        [sys.executable, "-m", module, "--help"], capture_output=True, text=True
    )
    assert by_script.returncode == by_module.returncode == 0
    assert by_script.stdout.split("\n", 1)[1] == by_module.stdout.split("\n", 1)[1]
    bad = subprocess.run([path, "no-such-command"], capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
