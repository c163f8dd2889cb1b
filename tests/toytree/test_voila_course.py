"""toytree.voila_course: the command that serves a notebook in Voila for a lecture."""

from __future__ import annotations

import os
from pathlib import Path

from toytree.voila_course import SHARE, voila_command

ROOT = Path(__file__).resolve().parents[2]
PREHEAT = ["--preheat_kernel=True", "--pool_size=1"]


def test_a_notebook_gets_a_preheated_kernel_a_folder_does_not():
    notebook = str(ROOT / "notebooks" / "03_eqb.ipynb")
    command, env = voila_command([notebook, "--port=8867"])
    assert command[1:] == ["-m", "voila", "--template=course", *PREHEAT, notebook, "--port=8867"]
    assert env["JUPYTER_PATH"].split(os.pathsep)[0] == str(SHARE)
    # Voila would preheat every notebook of a folder at once
    folder, _ = voila_command([str(ROOT / "notebooks")])
    assert not any(a.startswith(("--preheat", "--pool")) for a in folder)
    # the lecturer's own choice wins
    off, _ = voila_command([notebook, "--preheat_kernel=False"])
    assert [a for a in off if a.startswith("--preheat")] == ["--preheat_kernel=False"]
    assert "--pool_size=1" not in off
