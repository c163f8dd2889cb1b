"""``python -m toytree.voila_course NOTEBOOK [VOILA OPTIONS]``: a notebook in Voila, lecture-ready.

Voila with the course's template (``share/jupyter/voila/templates/course``): no request leaves
the machine (Voila's lab template links FontAwesome from a CDN), and the cells tagged
``remove-cell`` (self-checks, timings) are hidden as in the book. Options after NOTEBOOK go to
Voila unchanged.

A single notebook is served with a preheated kernel (Voila's ``--preheat_kernel=True``, a pool
of one): the server starts running the notebook as soon as it starts, before any page asks for
it. A page opened once that run is done is served at once; a page opened while it runs waits
for the rest of it (its widgets, the slider figures among them, are drawn only once the whole
notebook has run). After a page takes the kernel, the next one is preheated for a reload. A
folder is served without it (Voila would preheat every notebook under it at once).
``--preheat_kernel=False`` turns it off. (Voila 0.5.11's ``--progressive_rendering=True``,
which cannot be combined with it, is not used: here its pages never ran a cell.)
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

TEMPLATE = "course"
SHARE = Path(__file__).resolve().parents[1] / "share" / "jupyter"


def voila_command(arguments: list[str]) -> tuple[list[str], dict[str, str]]:
    """The command line and environment that serve ``arguments`` (a notebook or folder, then
    Voila's options) with the course template; Voila finds it on the Jupyter data path."""
    paths = [str(SHARE), os.environ.get("JUPYTER_PATH", "")]
    env = dict(os.environ, JUPYTER_PATH=os.pathsep.join(p for p in paths if p))
    preheat = []
    if arguments and Path(arguments[0]).is_file():
        if not any(a.startswith("--preheat_kernel") for a in arguments):
            preheat = ["--preheat_kernel=True", "--pool_size=1"]
    return [sys.executable, "-m", "voila", f"--template={TEMPLATE}", *preheat, *arguments], env


def main() -> None:
    if len(sys.argv) < 2:
        print("usage: python -m toytree.voila_course NOTEBOOK [VOILA OPTIONS]", file=sys.stderr)
        raise SystemExit(2)
    command, env = voila_command(sys.argv[1:])
    os.execve(command[0], command, env)


if __name__ == "__main__":
    main()
