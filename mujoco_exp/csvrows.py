"""Reading metrics.csv as its writers left it; the standard library only, so that the readers of
committed results (``mujoco_exp.studies``) load neither torch nor gymnasium."""

from __future__ import annotations

import csv
import io
from pathlib import Path


def complete_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file but a last one without its line end (a writer killed in the
    middle of it: its last number may be cut short); [] when there is no file."""
    if not path.exists():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    return list(csv.DictReader(io.StringIO(text, newline="")))
